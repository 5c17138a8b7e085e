"""Our exact derivatives (mtr_dyn.gravity_derivatives, inverse_dynamics_derivatives,
forward_dynamics_derivatives) against every engine adapter's, on the robots of
tests/helpers/engine_derivatives.py: Pinocchio and Drake exact, MuJoCo a finite-difference
reference with its own tolerance."""

from __future__ import annotations

import numpy as np
import pytest
from helpers.adapter_calls import rel
from helpers.engine_derivatives import (
    EXACT_RTOL,
    ROBOTS,
    adapter_derivatives,
    robots_and_adapters,
    sampled_states,
)

import mtr_dyn
from mtr_dyn.engines import derivative_methods as dm

pytestmark = pytest.mark.engines


def _ours(robot, q, v, a, tau) -> dict[str, np.ndarray]:
    dtau = mtr_dyn.inverse_dynamics_derivatives(robot, q, v, a)
    dqdd = mtr_dyn.forward_dynamics_derivatives(robot, q, v, tau)
    return {
        "dg_dq": mtr_dyn.gravity_derivatives(robot, q),
        "dtau_dq": dtau[0], "dtau_dv": dtau[1],
        "dqdd_dq": dqdd[0], "dqdd_dv": dqdd[1], "dqdd_dtau": dqdd[2],
    }


@pytest.mark.parametrize("engine", ("pinocchio", "mujoco", "drake"))
@pytest.mark.parametrize("name", ROBOTS)
def test_ours_agree_with_engine(name, engine):
    r = robots_and_adapters(name)
    tol = dm.MUJOCO_FD_RTOL if engine == "mujoco" else EXACT_RTOL
    q, v, a, tau = sampled_states(name)
    for i in range(len(q)):
        ours = _ours(r["ours"], q[i], v[i], a[i], tau[i])
        ref = adapter_derivatives(r[engine], q[i], v[i], a[i], tau[i])
        for key in ref:
            assert rel(ours[key], ref[key]) <= tol, (key, i, rel(ours[key], ref[key]))
