"""Resolved-motion rate control (``solve_ik``): it reaches targets that are reachable
(poses of the same robot near the start) away from singularities, and refuses bad input.
"""

from __future__ import annotations

import numpy as np
import pytest
from helpers.strategies import bounded, random_dh_chain, record_error, robots, states
from hypothesis import assume, given
from hypothesis import strategies as st

from mtr_dyn.errors import StateError
from mtr_dyn.io.dh import from_dh
from mtr_dyn.io.textbook import puma560
from mtr_dyn.kinematics.forward import link_pose
from mtr_dyn.kinematics.jacobian import geometric_jacobian
from mtr_dyn.kinematics.rmrc import solve_ik

# IK tolerances passed to solve_ik, and the check on its reported errors.
IK_TOL = 1e-9


def _ik_case(robot, data, link):
    q_star = data.draw(states(robot)).q
    J = geometric_jacobian(robot, q_star, link)
    s = np.linalg.svd(J, compute_uv=False)
    # Away from singularities: full column (or row) rank with margin.
    assume(s[min(6, robot.nv) - 1] > 0.05)
    dq = np.array([data.draw(bounded(-0.05, 0.05)) for _ in range(robot.nv)])
    q0 = q_star.copy()
    q0[robot.base_nq:] += dq[robot.base_nv:]
    T = link_pose(robot, q_star, link)
    res = solve_ik(robot, q0, link, T, tol_pos=IK_TOL, tol_rot=IK_TOL, max_steps=100)
    err = max(res.position_error, res.rotation_error)
    record_error("rmrc_final_pose_error", err)
    assert res.converged, res
    assert np.max(np.abs(link_pose(robot, res.q, link) - T)) < 1e-8


@given(rows=random_dh_chain(min_joints=1, max_joints=7), data=st.data())
def test_rmrc_reaches_reachable_targets_dh(rows, data):
    robot = from_dh(rows)
    _ik_case(robot, data, f"link{len(rows)}")


@given(st.data())
def test_rmrc_reaches_reachable_targets_random_tree(data):
    robot, _ = data.draw(robots())
    link = robot.bodies[-1].name
    assume(len(robot.support(len(robot.bodies) - 1)) + robot.base_nv > 0)
    _ik_case(robot, data, link)


def test_rmrc_puma_and_errors():
    robot = puma560()
    q_star = np.array([0.3, -0.5, 0.4, 0.8, -0.9, 0.2])
    T = link_pose(robot, q_star, "link6")
    res = solve_ik(robot, q_star + 0.3, "link6", T)
    assert res.converged and res.steps < 50
    with pytest.raises(StateError):
        solve_ik(robot, np.zeros((2, 6)), "link6", T)
    with pytest.raises(StateError):
        solve_ik(robot, np.zeros(6), "link6", np.eye(3))
