"""The records the validation side passes around, and the names it agrees on.

Quantities, pairs of implementations, tolerances and statuses; :class:`Comparison`,
:class:`FindingRecord` and :class:`RobotResult`. At the bottom of the subpackage:
comparing, diagnosing and running import it, and not each other.
"""

from __future__ import annotations

import itertools
from collections.abc import Iterable
from dataclasses import asdict, dataclass, field
from typing import Any

QUANTITIES: tuple[str, ...] = (
    "mass_matrix",
    "bias_forces",
    "gravity",
    "coriolis",
    "inverse_dynamics",
    "forward_dynamics",
    "jacobian",
    "kinetic_energy",
    "potential_energy",
)

#: Every implementation the check can compare: ours first, then the references.
IMPLEMENTATIONS: tuple[str, ...] = ("mtr_dyn", "pinocchio", "mujoco", "drake", "idyntree")
#: The old name of :data:`IMPLEMENTATIONS`, same meaning.
ENGINES: tuple[str, ...] = IMPLEMENTATIONS
#: The engines ``--engines`` selects from.
REFERENCE_ENGINES: tuple[str, ...] = IMPLEMENTATIONS[1:]
#: Every pair ``"a~b"`` in :data:`IMPLEMENTATIONS` order (10); the first three keep the
#: names of the three-implementation check, so stored results stay readable.
PAIRS: tuple[str, ...] = tuple(f"{a}~{b}" for a, b in itertools.combinations(IMPLEMENTATIONS, 2))


def pairs_of(names: Iterable[str]) -> tuple[str, ...]:
    """The pairs among ``names`` (any order, unknown names ignored), in PAIRS order."""
    chosen = set(names)
    return tuple(p for p in PAIRS if set(p.split("~")) <= chosen)


# Agreement threshold, relative and norm-wise, for every quantity and pair. The
# engines agree with each other to ~1e-15 (float64 round-off, growing about
# linearly with the depth of the tree and with cond(M) for forward dynamics); 1e-10
# leaves five orders of margin for round-off while any modelling or formula slip
# (a wrong inertia, frame or sign) shows up at 1e-6 or far above.
TOLERANCES: dict[str, float] = dict.fromkeys(QUANTITIES, 1e-10)
# Quantities that carry dynamics (mass, inertia, gravity); a robot where none of them
# could be compared is "vacuous": its agreement would be 0 = 0.
DYNAMIC_QUANTITIES: tuple[str, ...] = tuple(q for q in QUANTITIES if q != "jacobian")
STATUSES: tuple[str, ...] = ("agree", "disagree", "vacuous", "error")


@dataclass
class Comparison:
    """One quantity compared for one pair over all samples."""

    quantity: str
    pair: str
    max_abs: float
    max_rel: float
    tolerance: float
    passed: bool
    worst_sample: int
    rel_per_sample: list[float] = field(default_factory=list)


@dataclass
class FindingRecord:
    """A named observation about the robot or a disagreement, in plain words."""

    kind: str
    body: str | None
    detail: str


@dataclass
class RobotResult:
    """Everything the command line and the report show about one robot."""

    name: str
    source: str
    nq: int
    nv: int
    status: str  # "agree" | "disagree" | "error" | "vacuous"
    error: str | None
    comparisons: list[Comparison] = field(default_factory=list)
    not_compared: list[dict[str, str]] = field(default_factory=list)
    findings: list[FindingRecord] = field(default_factory=list)
    urdf_path: str | None = None
    srdf_path: str | None = None
    floating_base: bool = False
    joint_names: list[str] = field(default_factory=list)
    dof_names: list[str] = field(default_factory=list)
    seed: int | None = None
    worst: dict[str, Any] = field(default_factory=dict)
    mass_matrix_delta: dict[str, list[list[float]]] = field(default_factory=dict)
    body_table: list[dict[str, Any]] = field(default_factory=list)
    conventions: dict[str, Any] = field(default_factory=dict)
    engines_loaded: list[str] = field(default_factory=list)
    #: Selected implementation -> why it gave no values for this robot (an engine
    #: that was not selected is not listed).
    engines_absent: dict[str, str] = field(default_factory=dict)
    #: One vote per quantity some pair compared (see :mod:`.vote`).
    votes: list[dict[str, Any]] = field(default_factory=list)
    seconds: float = 0.0

    def to_json(self) -> dict[str, Any]:
        """A JSON-ready dict (see the schema in the README)."""
        return asdict(self)
