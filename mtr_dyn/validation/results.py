"""The records the validation side passes around, and the names it agrees on.

Quantities (views of :mod:`.quantities`, the table), pairs of implementations,
tolerances and statuses; :class:`Comparison`,
:class:`FindingRecord` and :class:`RobotResult`. At the bottom of the subpackage:
comparing, diagnosing and running import it, and not each other.
"""

from __future__ import annotations

import itertools
from collections.abc import Iterable
from dataclasses import asdict, dataclass, field
from typing import Any

from mtr_dyn.engines.base import ENGINE_NAMES
from mtr_dyn.validation import quantities

#: Every compared quantity, in the document's order: a view of the table
#: (:data:`mtr_dyn.validation.quantities.TABLE`), which says everything about each.
QUANTITIES: tuple[str, ...] = quantities.NAMES

#: Every implementation the check can compare: ours first, then the references.
#: The references are the engine registry's (``mtr_dyn.engines.base.ENGINES``), in order.
IMPLEMENTATIONS: tuple[str, ...] = ("mtr_dyn", *ENGINE_NAMES)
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


# Agreement threshold, relative and norm-wise, per quantity (the same for every pair):
# the table's, with its reason there (``quantities.AGREEMENT_TOLERANCE``). A pair with a
# finite-difference reference compares the derivatives within that engine's own named
# tolerance instead (:func:`mtr_dyn.validation.compare.pair_tolerance`).
TOLERANCES: dict[str, float] = quantities.tolerances()
#: The derivatives of the dynamics (the table's ``derivative`` records; their layouts
#: in their ``layout``): ∂/∂q is taken in the tangent space (along
#: ``configuration.integrate(q, ε e_k)``).
DERIVATIVE_QUANTITIES: tuple[str, ...] = quantities.DERIVATIVE_NAMES
#: How the report labels a pair in :attr:`RobotResult.finite_difference_pairs`.
FINITE_DIFFERENCE_LABEL = "finite-difference reference"
#: ``derivative_method`` of ours (the contract's ``derivative_methods.ANALYTICAL``).
OURS_DERIVATIVE_METHOD = "analytical"
# Quantities that carry dynamics (mass, inertia, gravity); a robot where none of them
# could be compared is "vacuous": its agreement would be 0 = 0.
DYNAMIC_QUANTITIES: tuple[str, ...] = quantities.DYNAMIC_NAMES
#: "invalid": the model has a finding of severity "error" (no rigid body has it, see
#: :mod:`.severities`), whatever the engines said (``compared_status`` keeps that).
STATUSES: tuple[str, ...] = ("agree", "disagree", "vacuous", "error", "invalid")
#: The severities of a finding, most severe first (the table: :mod:`.severities`).
SEVERITIES: tuple[str, ...] = ("error", "warning", "info")
#: The findings that make a row "disagree" with no failed quantity: an engine built other
#: joints than the file has (Pinocchio's MJCF parser keeps the world's first subtree; an
#: as-loaded loader's reduction), so no pair compares the whole model.
STRUCTURE_FINDINGS: tuple[str, ...] = ("engine_structure_differs", "as_loaded_structure")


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
    #: "error" (the model is physically invalid), "warning" (valid but suspicious) or
    #: "info"; a model finding's comes from the table in :mod:`.severities`.
    severity: str = "info"
    #: The model file and the 1-based line of the element the finding is about, when known.
    file: str | None = None
    line: int | None = None


@dataclass
class RobotResult:
    """Everything the command line and the report show about one robot."""

    name: str
    source: str
    nq: int
    nv: int
    status: str  # "agree" | "disagree" | "error" | "vacuous" | "invalid"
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
    #: Implementation -> how it computes the derivatives of the dynamics (its
    #: ``derivative_method``: "analytical", "finite differences", "automatic
    #: differentiation", "none"); an engine without the attribute is not listed.
    derivative_methods: dict[str, str] = field(default_factory=dict)
    #: Pairs whose derivatives are compared with a finite-difference reference (an
    #: implementation with ``derivative_method`` "finite differences", MuJoCo), within
    #: that engine's tolerance: the report labels them "finite-difference reference".
    finite_difference_pairs: list[str] = field(default_factory=list)
    #: Implementation -> {quantity: why it gave no values for that quantity} (an
    #: engine that has no derivatives, or not on this model).
    quantities_unavailable: dict[str, dict[str, str]] = field(default_factory=dict)
    #: One vote per quantity some pair compared (see :mod:`.vote`).
    votes: list[dict[str, Any]] = field(default_factory=list)
    #: The causes of the votes' minorities, the largest first (see :mod:`.causes`):
    #: engine, kind, bodies (the cause first), elements with file and line, amount.
    causes: list[dict[str, Any]] = field(default_factory=list)
    seconds: float = 0.0
    #: The status the comparisons gave ("agree", "disagree", "vacuous", "error"), kept
    #: when a model finding of severity "error" makes ``status`` "invalid" (``--fail-on``
    #: reads both); None in a row written before it existed.
    compared_status: str | None = None

    def to_json(self) -> dict[str, Any]:
        """A JSON-ready dict (see the schema in the README)."""
        return asdict(self)
