"""The nine quantities as calls on an engine adapter, and the relative error the adapter
tests use: one table for the Pinocchio/MuJoCo, Drake and iDynTree adapter tests."""

from __future__ import annotations

import numpy as np

#: quantity -> f(engine, q, v, a, tau, link) in our layout.
QUANTITIES = {
    "mass_matrix": lambda e, q, v, a, t, link: e.mass_matrix(q),
    "bias_forces": lambda e, q, v, a, t, link: e.bias_forces(q, v),
    "gravity": lambda e, q, v, a, t, link: e.gravity(q),
    "coriolis": lambda e, q, v, a, t, link: e.coriolis(q, v),
    "inverse_dynamics": lambda e, q, v, a, t, link: e.inverse_dynamics(q, v, a),
    "forward_dynamics": lambda e, q, v, a, t, link: e.forward_dynamics(q, v, t),
    "jacobian": lambda e, q, v, a, t, link: e.jacobian(q, link),
    "kinetic_energy": lambda e, q, v, a, t, link: e.kinetic_energy(q, v),
    "potential_energy": lambda e, q, v, a, t, link: e.potential_energy(q),
}


def rel(x, ref) -> float:
    """``‖x − ref‖ / ‖ref‖`` (Frobenius / 2-norm), with a 1e-300 floor."""
    x, ref = np.atleast_1d(np.asarray(x, float)), np.atleast_1d(np.asarray(ref, float))
    return float(np.linalg.norm(x - ref) / max(np.linalg.norm(ref), 1e-300))
