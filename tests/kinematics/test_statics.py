"""Statics: τ = Jᵀ F against the force recursion (resolved-motion rate control:
tests/kinematics/test_rmrc.py)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from helpers.strategies import bounded, record_error, robots, states
from hypothesis import given
from hypothesis import strategies as st

from mtr_dyn.errors import StateError
from mtr_dyn.io.dh import to_urdf
from mtr_dyn.io.textbook import planar_elbow, puma560
from mtr_dyn.io.urdf import robot_from_urdf_text
from mtr_dyn.kinematics.forward import link_pose
from mtr_dyn.kinematics.statics import joint_torques_from_wrench, static_recursion
from mtr_dyn.model.rotations import matrix_from_quaternion

# Two exact routes (Jacobian vs recursion) on wrenches of ±10 N over metre-scale
# trees: round-off ~1e-14; a wrong lever arm or frame is an O(1) error.
STATICS_ATOL = 1e-9


def wrenches():
    return st.tuples(*(bounded(-10, 10) for _ in range(6))).map(np.array)


@given(st.data())
def test_jacobian_transpose_equals_recursion(data):
    robot, _ = data.draw(robots())
    q = data.draw(states(robot)).q
    link = data.draw(st.sampled_from(robot.link_names))
    W = data.draw(wrenches())
    point = np.array(data.draw(st.tuples(*(bounded(-0.3, 0.3) for _ in range(3)))))
    a = joint_torques_from_wrench(robot, q, link, W, point)
    b = static_recursion(robot, q, link, W, point)
    err = float(np.max(np.abs(a - b)))
    record_error("JT_F_vs_static_recursion", err)
    assert err < STATICS_ATOL


@given(st.data())
def test_statics_batched(data):
    robot, _ = data.draw(robots())
    qs = np.stack([data.draw(states(robot)).q for _ in range(3)])
    Ws = np.stack([data.draw(wrenches()) for _ in range(3)])
    link = robot.link_names[-1]
    a, b = joint_torques_from_wrench(robot, qs, link, Ws), static_recursion(robot, qs, link, Ws)
    assert a.shape == b.shape == (3, robot.nv)
    for i in range(3):
        np.testing.assert_allclose(b[i], static_recursion(robot, qs[i], link, Ws[i]),
                                   rtol=0, atol=1e-13)
    np.testing.assert_allclose(a, b, rtol=0, atol=STATICS_ATOL)


def test_planar_elbow_tip_force_by_hand():
    """τ = Jᵀ f for a tip force (lecture: velocity-force duality), against r × f."""
    robot = planar_elbow(1.0, 0.8)
    q = np.array([0.4, 0.9])
    f = np.array([2.0, -3.0, 0.0])
    tip = np.array([math.cos(0.4) + 0.8 * math.cos(1.3), math.sin(0.4) + 0.8 * math.sin(1.3)])
    elbow = np.array([math.cos(0.4), math.sin(0.4)])
    tau = static_recursion(robot, q, "link2", np.r_[f, 0, 0, 0])
    cross = lambda r, f: r[0] * f[1] - r[1] * f[0]  # noqa: E731
    np.testing.assert_allclose(tau, [cross(tip, f), cross(tip - elbow, f)], rtol=0, atol=1e-14)


def test_floating_base_entries_are_base_wrench():
    fb = robot_from_urdf_text(to_urdf(puma560()), True)
    quat = np.array([0.1, -0.3, 0.2, 0.9])
    quat /= np.linalg.norm(quat)
    q = np.r_[0.3, -0.2, 0.5, quat, np.zeros(6) + 0.2]
    W = np.array([1.0, 2.0, -1.0, 0.3, -0.5, 0.2])
    tau = static_recursion(fb, q, "link6", W)
    R = matrix_from_quaternion(quat)
    p = link_pose(fb, q, "link6")[:3, 3]
    np.testing.assert_allclose(tau[:3], R.T @ W[:3], rtol=0, atol=1e-13)
    np.testing.assert_allclose(tau[3:6], R.T @ (W[3:] + np.cross(p - q[:3], W[:3])),
                               rtol=0, atol=1e-13)


def test_statics_input_errors():
    robot = planar_elbow()
    with pytest.raises(StateError):
        static_recursion(robot, [0.0, 0.0], "link2", [1.0, 2.0])
    with pytest.raises(StateError):
        joint_torques_from_wrench(robot, [0.0, 0.0], "link2", [math.nan] * 6)
