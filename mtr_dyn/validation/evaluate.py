"""Every quantity of the check, from our formulas (batched) and from an engine adapter.

:func:`evaluate_ours` is looked up through this module by the check, so that fault
injection can replace it.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from .. import dynamics as dyn
from ..jacobian import link_jacobians
from ..model import Robot


def jacobian_links(robot: Robot) -> list[str]:
    """Links whose Jacobians are compared: the frame of every moving body."""
    start = 0 if robot.floating_base else 1
    return [robot.bodies[b].name for b in range(start, len(robot.bodies))]


# ------------------------------------------------------------------ evaluation --
def evaluate_ours(
    robot: Robot, q: np.ndarray, v: np.ndarray, a: np.ndarray, tau: np.ndarray
) -> dict[str, np.ndarray]:
    """Every quantity from our formulas, batched over the samples."""
    out: dict[str, np.ndarray] = {}
    out["mass_matrix"] = dyn.mass_matrix(robot, q)
    out["gravity"] = dyn.gravity_vector(robot, q)
    out["coriolis"] = dyn.coriolis_forces(robot, q, v)
    out["bias_forces"] = out["coriolis"] + out["gravity"]
    out["inverse_dynamics"] = np.einsum("bij,bj->bi", out["mass_matrix"], a) + out["bias_forces"]
    try:
        out["forward_dynamics"] = dyn.forward_dynamics(robot, q, v, tau)
    except np.linalg.LinAlgError:
        # D is singular (a massless moving body): no acceleration is defined.
        out["forward_dynamics"] = np.full_like(tau, np.nan)
    out["kinetic_energy"] = 0.5 * np.einsum("bi,bij,bj->b", v, out["mass_matrix"], v)
    out["potential_energy"] = dyn.potential_energy(robot, q)
    # Stacked (6 · n_links, nv) per sample, as the engines' Jacobians are stacked.
    J = link_jacobians(robot, q, jacobian_links(robot))
    out["jacobian"] = J.reshape(len(q), -1, robot.nv)
    return out


def evaluate_engine(
    engine: Any,
    links: Sequence[str],
    q: np.ndarray,
    v: np.ndarray,
    a: np.ndarray,
    tau: np.ndarray,
) -> dict[str, np.ndarray]:
    """Every quantity from an engine adapter, one state at a time."""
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
    return {
        k: np.array([np.asarray(f(i), dtype=float) for i in range(n)]) for k, f in calls.items()
    }
