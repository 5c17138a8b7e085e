"""The table of compared quantities: one frozen :class:`Quantity` per quantity of the check.

A record says everything the check needs to know about one quantity: its name (the key
in every document), its tolerance and its floor with their reasons, how ours is taken
(a field of :class:`mtr_dyn.dynamics.terms.Terms`, or a small function of it, or of
:mod:`mtr_dyn.dynamics.derivatives`), the adapter method every engine exposes for it
(the ``Engine`` contract's method of that name), which of the sample's arrays it is
called with and how its result is stacked, what the model must carry for it to be
nonzero, and the fault groups it belongs to. The order of :data:`TABLE` is the order of
the quantities in the results document, the report and every printed line.

Adding a quantity: one record here, the method on each engine adapter (an engine that
cannot give it raises :class:`mtr_dyn.engines.QuantityUnavailable`), and its ``Terms``
field if it is new. Everything else (``results.QUANTITIES``, the tolerances, the floors,
the evaluation of ours and of the engines, the report, the formats) reads this table.

At the bottom of :mod:`mtr_dyn.validation`, next to :mod:`.results`: it imports the
formulas below and nothing of the validation side.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from mtr_dyn.dynamics import derivatives
from mtr_dyn.dynamics.terms import Terms
from mtr_dyn.model.robot import Robot

# ------------------------------------------------------------------- tolerances --
# Agreement threshold, relative and norm-wise, for every quantity and pair. The
# engines agree with each other to ~1e-15 (float64 round-off, growing about
# linearly with the depth of the tree and with cond(M) for forward dynamics); 1e-10
# leaves five orders of margin for round-off while any modelling or formula slip
# (a wrong inertia, frame or sign) shows up at 1e-6 or far above.
# The derivatives (issue 14) keep it for exact implementations (ours, Pinocchio's
# analytical ones, Drake's automatic differentiation): they are as exact as the
# dynamics. A pair with a finite-difference reference (MuJoCo) is compared within
# that engine's own named tolerance instead (:func:`derivative_tolerance`).
AGREEMENT_TOLERANCE = 1e-10
#: The reason of :data:`AGREEMENT_TOLERANCE` for the dynamics, in one line.
ROUND_OFF = (
    "The engines agree to ~1e-15 (float64 round-off, growing with the depth of the tree); "
    "1e-10 leaves five orders of margin while a modelling or formula slip shows at 1e-6."
)
#: The same for forward dynamics (its per-sample widening: ``solves_with_mass_matrix``).
ROUND_OFF_SOLVE = (
    "Round-off as the other dynamics (1e-10, five orders of margin), widened per sample to "
    "10·cond(M)·eps where solving with M loses more."
)
#: The same for the derivatives.
ROUND_OFF_DERIVATIVE = (
    "Exact implementations (ours, Pinocchio's analytical ones, Drake's automatic "
    "differentiation) are as exact as the dynamics; a pair with a finite-difference "
    "reference (MuJoCo) is compared within that engine's own named tolerance instead."
)

# ----------------------------------------------------------------------- floors --
#: The robot's natural scales a floor is taken from (each times
#: ``compare.REL_FLOOR_FRACTION``; computed by ``compare.quantity_floors`` from our own
#: values: ``‖M‖`` the largest over samples, the reach ``L`` the largest com distance
#: from the root origin, the total mass ``m`` and ``|g|``).
SCALES: dict[str, str] = {
    "inertia": "‖M‖",
    "force": "max(‖M‖·(1 rad/s²), m |g| L)",
    "gravity_moment": "m |g| L",
    "unit": "1",
    "none": "0",
    "reach": "max(L, 1)",
}

# ------------------------------------------------------------- engine side ------
#: The arrays of a sample an adapter method may be called with, by name: the
#: configuration, velocity, acceleration and the shared joint forces of one state
#: (indexed per state), and the links whose Jacobians are compared (the same list at
#: every state).
ARGUMENTS: tuple[str, ...] = ("q", "v", "a", "tau", "links")
#: How one state's result of an adapter method becomes the quantity's value.
STACKINGS: dict[str, str] = {
    "value": "the result as it is (an array or a number)",
    "columns": "the returned blocks side by side (concatenated along the last axis)",
    "rows": "the returned blocks, one per link, stacked by rows; no links: (0, nv)",
}

# --------------------------------------------------------------------- carries ---
#: What the model must have for a quantity to be nonzero (``compare.trivially_zero``).
CARRIES: dict[str, str] = {
    "kinematics": "only the kinematics: never zero by construction",
    "inertia": "moving mass, inertia or armature",
    "gravity": "moving mass and gravity",
}

# ----------------------------------------------------------------- fault groups --
#: The fault groups: each is named by the quantity a mistake corrupts first, and
#: holds every quantity re-derived from it (the formula faults recompute them:
#: ``b = C q̇ + g``, ``τ = D a + b``, ``q̈ = D⁻¹(τ − b)``, ``K = ½ q̇ᵀ D q̇``) or that
#: the same model mistake corrupts. :func:`fault_group` lists a group.
FAULT_GROUPS: dict[str, str] = {
    "mass_matrix": "A mistake in D (inertia, armature, Jacobian columns) corrupts D, τ, q̈ "
    "and K.",
    "coriolis": "A mistake in C q̇ corrupts C q̇, b = C q̇ + g, τ and q̈.",
    "gravity": "A mistake in g or in the model's gravity corrupts g, b, τ, q̈ and P.",
    "inverse_dynamics_derivatives": "A mistake in ∂τ/∂q corrupts ∂τ/∂(q, q̇) and "
    "∂q̈ = −D⁻¹ ∂τ re-derived from it.",
}


# ------------------------------------------------------------------ ours' side --
def _forward_dynamics(terms: Terms) -> Any:
    """q̈, NaN where D is singular (no acceleration is defined: ``Terms.qdd`` is None)."""
    return terms.qdd if terms.qdd is not None else np.full_like(terms.tau, np.nan)


def _gravity_derivatives(robot: Robot, q: Any, v: Any, a: Any, tau: Any) -> Any:
    return np.asarray(derivatives.gravity_derivatives(robot, q))


def _inverse_dynamics_derivatives(robot: Robot, q: Any, v: Any, a: Any, tau: Any) -> Any:
    return np.concatenate(derivatives.inverse_dynamics_derivatives(robot, q, v, a), axis=-1)


def _forward_dynamics_derivatives(robot: Robot, q: Any, v: Any, a: Any, tau: Any) -> Any:
    """``[∂q̈/∂q | ∂q̈/∂q̇ | ∂q̈/∂τ]`` at ``tau``; NaN where D is singular."""
    try:
        blocks = derivatives.forward_dynamics_derivatives(robot, q, v, tau)
        return np.concatenate(blocks, axis=-1)
    except np.linalg.LinAlgError:
        return np.full((len(q), robot.nv, 3 * robot.nv), np.nan)


#: ours from the derivatives: f(robot, q, v, a, tau), batched over the samples.
FromDerivatives = Callable[[Robot, Any, Any, Any, Any], Any]


@dataclass(frozen=True)
class Quantity:
    """One compared quantity.

    Attributes:
        name: the key in every document and dict of values.
        layout: its value at one state, in words.
        tolerance: relative, norm-wise agreement threshold (``results.TOLERANCES``).
        tolerance_reason: why that value, one sentence.
        floor: the robot scale (a key of :data:`SCALES`) of the error's denominator floor.
        floor_reason: why that scale, one sentence.
        terms: ours from :class:`~mtr_dyn.dynamics.terms.Terms`: a field name or a small
            function of the Terms (None: ``from_derivatives``).
        from_derivatives: ours from :mod:`mtr_dyn.dynamics.derivatives`, a function of
            (robot, q, v, a, tau) (None: ``terms``).
        method: the adapter method every engine exposes for it.
        arguments: the sample's arrays it is called with (names in :data:`ARGUMENTS`).
        stack: how one state's result is stacked (a key of :data:`STACKINGS`).
        carries: what the model must have for it to be nonzero (a key of :data:`CARRIES`).
        solves_with_mass_matrix: computed by solving with D: its tolerance is widened by
            cond(D) (``compare.forward_dynamics_tolerance``).
        fault_groups: the fault groups it belongs to (keys of :data:`FAULT_GROUPS`).
    """

    name: str
    layout: str
    tolerance: float
    tolerance_reason: str
    floor: str
    floor_reason: str
    method: str
    arguments: tuple[str, ...]
    terms: str | Callable[[Terms], Any] | None = None
    from_derivatives: FromDerivatives | None = None
    stack: str = "value"
    carries: str = "inertia"
    solves_with_mass_matrix: bool = False
    fault_groups: tuple[str, ...] = ()

    @property
    def derivative(self) -> bool:
        """A derivative of the dynamics (evaluated only when the derivatives are)."""
        return self.from_derivatives is not None

    def ours(self, terms: Terms) -> Any:
        """Ours from one :func:`mtr_dyn.dynamics.terms.evaluate` (not a derivative)."""
        if self.terms is None:
            raise ValueError(f"{self.name} is not taken from Terms")
        return getattr(terms, self.terms) if isinstance(self.terms, str) else self.terms(terms)


TABLE: tuple[Quantity, ...] = (
    Quantity(
        "mass_matrix", "D (nv, nv)", AGREEMENT_TOLERANCE, ROUND_OFF,
        "inertia", "The joint-space inertia is judged against ‖M‖.",
        "mass_matrix", ("q",), terms="D", fault_groups=("mass_matrix",),
    ),
    Quantity(
        "bias_forces", "b = C q̇ + g (nv,)", AGREEMENT_TOLERANCE, ROUND_OFF,
        "force", "Generalised forces: max(‖M‖·(1 rad/s²), m |g| L).",
        "bias_forces", ("q", "v"), terms="bias", fault_groups=("coriolis", "gravity"),
    ),
    Quantity(
        "gravity", "g (nv,)", AGREEMENT_TOLERANCE, ROUND_OFF,
        "force", "Generalised forces: max(‖M‖·(1 rad/s²), m |g| L).",
        "gravity", ("q",), terms="gravity", carries="gravity", fault_groups=("gravity",),
    ),
    Quantity(
        "coriolis", "C q̇ (nv,)", AGREEMENT_TOLERANCE, ROUND_OFF,
        "inertia", "Coriolis forces: ‖M‖·(1 rad/s)².",
        "coriolis", ("q", "v"), terms="coriolis", fault_groups=("coriolis",),
    ),
    Quantity(
        "inverse_dynamics", "τ = D a + b (nv,)", AGREEMENT_TOLERANCE, ROUND_OFF,
        "force", "Generalised forces: max(‖M‖·(1 rad/s²), m |g| L).",
        "inverse_dynamics", ("q", "v", "a"), terms="tau",
        fault_groups=("mass_matrix", "coriolis", "gravity"),
    ),
    Quantity(
        "forward_dynamics", "q̈ = D⁻¹(τ − b) at the shared τ (nv,)",
        AGREEMENT_TOLERANCE, ROUND_OFF_SOLVE,
        "unit", "Accelerations: 1 rad/s².",
        "forward_dynamics", ("q", "v", "tau"), terms=_forward_dynamics,
        solves_with_mass_matrix=True, fault_groups=("mass_matrix", "coriolis", "gravity"),
    ),
    Quantity(
        "gravity_derivatives", "∂g/∂q (nv, nv)", AGREEMENT_TOLERANCE, ROUND_OFF_DERIVATIVE,
        "gravity_moment", "The derivative ∂g/∂q: m |g| L per rad.",
        "gravity_derivatives", ("q",), from_derivatives=_gravity_derivatives,
        carries="gravity",
    ),
    Quantity(
        "inverse_dynamics_derivatives", "[∂τ/∂q | ∂τ/∂q̇] (nv, 2 nv)",
        AGREEMENT_TOLERANCE, ROUND_OFF_DERIVATIVE,
        "force", "The derivatives ∂τ/∂(q, q̇): as the forces (per rad, per rad/s).",
        "inverse_dynamics_derivatives", ("q", "v", "a"),
        from_derivatives=_inverse_dynamics_derivatives, stack="columns",
        fault_groups=("inverse_dynamics_derivatives",),
    ),
    Quantity(
        "forward_dynamics_derivatives", "[∂q̈/∂q | ∂q̈/∂q̇ | ∂q̈/∂τ] at the shared τ (nv, 3 nv)",
        AGREEMENT_TOLERANCE, ROUND_OFF_DERIVATIVE,
        "none", "None: ∂q̈/∂τ = D⁻¹ is never zero, and its scale is 1/D's, which a floor "
        "from ‖D‖ would misjudge.",
        "forward_dynamics_derivatives", ("q", "v", "tau"),
        from_derivatives=_forward_dynamics_derivatives, stack="columns",
        solves_with_mass_matrix=True, fault_groups=("inverse_dynamics_derivatives",),
    ),
    Quantity(
        "jacobian", "the moving links' Jacobians stacked by rows (6 L, nv)",
        AGREEMENT_TOLERANCE, ROUND_OFF,
        "reach", "Jacobians: max(L, 1).",
        "jacobians", ("q", "links"), terms="jacobians", stack="rows", carries="kinematics",
    ),
    Quantity(
        "kinetic_energy", "K = ½ q̇ᵀ D q̇ ()", AGREEMENT_TOLERANCE, ROUND_OFF,
        "inertia", "Kinetic energy: ‖M‖·(1 rad/s)².",
        "kinetic_energy", ("q", "v"), terms="kinetic_energy", fault_groups=("mass_matrix",),
    ),
    Quantity(
        "potential_energy", "P = −Σ m gᵀ c ()", AGREEMENT_TOLERANCE, ROUND_OFF,
        "gravity_moment", "Potential energy: m |g| L.",
        "potential_energy", ("q",), terms="potential_energy", carries="gravity",
        fault_groups=("gravity",),
    ),
)

#: Name -> record.
BY_NAME: dict[str, Quantity] = {r.name: r for r in TABLE}
#: Every quantity, in the document's order (``results.QUANTITIES``).
NAMES: tuple[str, ...] = tuple(r.name for r in TABLE)
#: The derivatives of the dynamics (``results.DERIVATIVE_QUANTITIES``).
DERIVATIVE_NAMES: tuple[str, ...] = tuple(r.name for r in TABLE if r.derivative)
#: Quantities that carry dynamics (``results.DYNAMIC_QUANTITIES``): a robot where none
#: of them could be compared is "vacuous".
DYNAMIC_NAMES: tuple[str, ...] = tuple(r.name for r in TABLE if r.carries != "kinematics")
#: Quantities zero without moving mass or without gravity.
GRAVITATIONAL_NAMES: tuple[str, ...] = tuple(r.name for r in TABLE if r.carries == "gravity")


def tolerances() -> dict[str, float]:
    """A fresh dict name -> tolerance, in table order."""
    return {r.name: r.tolerance for r in TABLE}


def fault_group(group: str) -> tuple[str, ...]:
    """The quantities of a fault group: the one named by it first, then the others in
    table order (the order the fault table lists them)."""
    if group not in FAULT_GROUPS:
        raise KeyError(f"no fault group {group!r}; known: {', '.join(FAULT_GROUPS)}")
    rest = tuple(r.name for r in TABLE if group in r.fault_groups and r.name != group)
    return (group, *rest)


__all__ = [
    "AGREEMENT_TOLERANCE",
    "ARGUMENTS",
    "BY_NAME",
    "CARRIES",
    "DERIVATIVE_NAMES",
    "DYNAMIC_NAMES",
    "FAULT_GROUPS",
    "GRAVITATIONAL_NAMES",
    "NAMES",
    "SCALES",
    "STACKINGS",
    "TABLE",
    "Quantity",
    "fault_group",
    "tolerances",
]
