"""Every quantity of the check, from our formulas (batched) and from an engine adapter.

:func:`evaluate_ours` reaches the check in
:class:`~mtr_dyn.validation.implementations.Implementations` (a fault hands in another).

The derivatives (``results.DERIVATIVE_QUANTITIES``) are stacked column blocks:
``[∂τ/∂q | ∂τ/∂q̇]`` and ``[∂q̈/∂q | ∂q̈/∂q̇ | ∂q̈/∂τ]``. The forward-dynamics ones are
taken at the check's shared τ = D a + b, so at q̈ = a (to round-off): each
implementation solves its own forward dynamics there, which is the cost of one more
inverse-dynamics derivative and one solve with D per sample.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from mtr_dyn.dynamics import derivatives
from mtr_dyn.dynamics.terms import evaluate, moving_links
from mtr_dyn.model.robot import Robot
from mtr_dyn.validation.results import DERIVATIVE_QUANTITIES


def jacobian_links(robot: Robot) -> list[str]:
    """Links whose Jacobians are compared: the frame of every moving body."""
    return list(moving_links(robot))


# ------------------------------------------------------------------ evaluation --
def evaluate_ours(
    robot: Robot,
    q: np.ndarray,
    v: np.ndarray,
    a: np.ndarray,
    tau: np.ndarray,
    with_derivatives: bool = True,
    *,
    threads: int | None = None,
) -> dict[str, np.ndarray]:
    """Every quantity from our formulas, batched over the samples (the derivatives
    only ``with_derivatives``): one :func:`mtr_dyn.evaluate` (one forward kinematics
    per state, the batch split over ``threads``) gives all but the derivatives."""
    out: dict[str, np.ndarray] = {}
    if with_derivatives:
        out.update(derivatives_ours(robot, q, v, a, tau))
    try:
        terms = evaluate(robot, q, v, a, tau, threads=threads)
        qdd = terms.qdd
    except np.linalg.LinAlgError:
        # D is singular (a massless moving body): no acceleration is defined.
        terms = evaluate(robot, q, v, a, threads=threads)
        qdd = np.full_like(tau, np.nan)
    out["mass_matrix"] = terms.D
    out["gravity"] = terms.gravity
    out["coriolis"] = terms.coriolis
    out["bias_forces"] = terms.bias
    out["inverse_dynamics"] = terms.tau
    out["forward_dynamics"] = qdd
    out["kinetic_energy"] = terms.kinetic_energy
    out["potential_energy"] = terms.potential_energy
    # Stacked (6 · n_links, nv) per sample, as the engines' Jacobians are stacked.
    out["jacobian"] = terms.jacobians
    return out


def derivatives_ours(
    robot: Robot, q: np.ndarray, v: np.ndarray, a: np.ndarray, tau: np.ndarray
) -> dict[str, np.ndarray]:
    """The three derivative quantities from :mod:`mtr_dyn.dynamics.derivatives`, batched; the
    forward-dynamics ones NaN where D is singular (no acceleration is defined)."""
    out = {"gravity_derivatives": np.asarray(derivatives.gravity_derivatives(robot, q))}
    out["inverse_dynamics_derivatives"] = np.concatenate(
        derivatives.inverse_dynamics_derivatives(robot, q, v, a), axis=-1
    )
    try:
        blocks = derivatives.forward_dynamics_derivatives(robot, q, v, tau)
        out["forward_dynamics_derivatives"] = np.concatenate(blocks, axis=-1)
    except np.linalg.LinAlgError:
        out["forward_dynamics_derivatives"] = np.full((len(q), robot.nv, 3 * robot.nv), np.nan)
    return out


def _engine_derivative_calls(
    engine: Any, q: np.ndarray, v: np.ndarray, a: np.ndarray, tau: np.ndarray
) -> dict[str, Callable[[int], Any]]:
    """The adapter calls of the derivative quantities (single state, blocks stacked)."""

    def stacked(method: str, *args: np.ndarray) -> Callable[[int], Any]:
        f = getattr(engine, method)
        return lambda i: np.concatenate([np.asarray(x) for x in f(*(x[i] for x in args))], -1)

    return {
        "gravity_derivatives": lambda i: engine.gravity_derivatives(q[i]),
        "inverse_dynamics_derivatives": stacked("inverse_dynamics_derivatives", q, v, a),
        "forward_dynamics_derivatives": stacked("forward_dynamics_derivatives", q, v, tau),
    }


def engine_derivatives(
    engine: Any,
    q: np.ndarray,
    v: np.ndarray,
    a: np.ndarray,
    tau: np.ndarray,
    unavailable: dict[str, str],
) -> dict[str, np.ndarray]:
    """The derivative quantities an adapter gives, one state at a time.

    A quantity the adapter has no method for, or for which it raises
    :class:`mtr_dyn.engines.QuantityUnavailable` (at any sample), is left out and its
    reason put in ``unavailable``; any other error propagates (the engine failed).
    """
    from mtr_dyn.engines import QuantityUnavailable

    out: dict[str, np.ndarray] = {}
    who = type(engine).__name__
    for quantity in DERIVATIVE_QUANTITIES:
        if not callable(getattr(engine, quantity, None)):
            unavailable[quantity] = f"{who} has no {quantity} method"
            continue
        call = _engine_derivative_calls(engine, q, v, a, tau)[quantity]
        try:
            out[quantity] = np.array([np.asarray(call(i), dtype=float) for i in range(len(q))])
        except QuantityUnavailable as exc:
            unavailable[quantity] = " ".join(str(exc).split()) or f"{who}: unavailable"
    return out


def evaluate_engine(
    engine: Any,
    links: Sequence[str],
    q: np.ndarray,
    v: np.ndarray,
    a: np.ndarray,
    tau: np.ndarray,
    with_derivatives: bool = True,
    unavailable: dict[str, str] | None = None,
) -> dict[str, np.ndarray]:
    """Every quantity from an engine adapter, one state at a time; the derivatives
    only ``with_derivatives``, those the engine cannot give left out with the reason
    in ``unavailable`` (see :func:`engine_derivatives`)."""
    n = len(q)
    calls: dict[str, Callable[[int], Any]] = {
        "mass_matrix": lambda i: engine.mass_matrix(q[i]),
        "bias_forces": lambda i: engine.bias_forces(q[i], v[i]),
        "gravity": lambda i: engine.gravity(q[i]),
        "coriolis": lambda i: engine.coriolis(q[i], v[i]),
        "inverse_dynamics": lambda i: engine.inverse_dynamics(q[i], v[i], a[i]),
        "forward_dynamics": lambda i: engine.forward_dynamics(q[i], v[i], tau[i]),
        "kinetic_energy": lambda i: engine.kinetic_energy(q[i], v[i]),
        "potential_energy": lambda i: engine.potential_energy(q[i]),
        "jacobian": lambda i: (
            np.concatenate(engine.jacobians(q[i], links), axis=0)
            if links
            else np.zeros((0, len(v[i])))
        ),
    }
    out = {
        k: np.array([np.asarray(f(i), dtype=float) for i in range(n)]) for k, f in calls.items()
    }
    if with_derivatives:
        sink: dict[str, str] = {} if unavailable is None else unavailable
        out.update(engine_derivatives(engine, q, v, a, tau, sink))
    return out
