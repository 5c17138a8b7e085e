"""Geometric Jacobian against finite differences of forward kinematics (random trees, DH)."""

from __future__ import annotations

import numpy as np
from helpers.strategies import random_dh_chain, record_error, robots, states
from hypothesis import given
from hypothesis import strategies as st

from mtr_dyn.io.dh import dh_forward, from_dh
from mtr_dyn.kinematics.forward import link_pose
from mtr_dyn.kinematics.jacobian import geometric_jacobian
from mtr_dyn.model.rotations import (
    matrix_from_axis_angle,
    matrix_from_quaternion,
    quaternion_from_matrix,
    rotation_vector_from_matrix,
)

# Central-difference step: truncation error ~ h² |f'''| ~ 1e-12 for metre-scale trees,
# round-off ~ eps |f| / h ~ 1e-10; both far below FD_ATOL.
FD_STEP = 1e-6
# Jacobian entries are O(1..5) m/rad; a wrong column or sign is an O(0.1..1) error.
FD_ATOL = 1e-7
# FK by two exact routes (DH product vs our tree walk) differs only by round-off.
EXACT_ATOL = 1e-12


def displaced(robot, q, k, h):
    """q moved by h along velocity direction k (quasi-velocity for the base)."""
    out = q.copy()
    if robot.floating_base and k < 6:
        R = matrix_from_quaternion(q[3:7])
        if k < 3:
            out[0:3] = q[0:3] + R[:, k] * h
        else:
            e = np.zeros(3)
            e[k - 3] = 1.0
            out[3:7] = quaternion_from_matrix(R @ matrix_from_axis_angle(e, h))
        return out
    out[robot.base_nq + k - robot.base_nv] += h
    return out


def fd_jacobian(robot, q, link, point):
    J = np.zeros((6, robot.nv))
    for k in range(robot.nv):
        Tp = link_pose(robot, displaced(robot, q, k, FD_STEP), link)
        Tm = link_pose(robot, displaced(robot, q, k, -FD_STEP), link)
        pp = Tp[:3, 3] + Tp[:3, :3] @ point
        pm = Tm[:3, 3] + Tm[:3, :3] @ point
        J[:3, k] = (pp - pm) / (2 * FD_STEP)
        J[3:, k] = rotation_vector_from_matrix(Tp[:3, :3] @ Tm[:3, :3].T) / (2 * FD_STEP)
    return J


@given(st.data())
def test_jacobian_matches_finite_differences_random_tree(data):
    robot, _ = data.draw(robots())
    q = data.draw(states(robot)).q
    link = data.draw(st.sampled_from(robot.link_names))
    point = np.array(data.draw(st.tuples(*(st.floats(-0.3, 0.3) for _ in range(3)))))
    J = geometric_jacobian(robot, q, link, point)
    err = float(np.max(np.abs(J - fd_jacobian(robot, q, link, point))))
    record_error("jacobian_vs_fd_random_urdf", err)
    assert err < FD_ATOL


@given(st.data())
def test_jacobian_batch_equals_single(data):
    robot, _ = data.draw(robots())
    qs = np.stack([data.draw(states(robot)).q for _ in range(3)])
    link = robot.link_names[-1]
    Jb = geometric_jacobian(robot, qs, link)
    for i in range(3):
        np.testing.assert_allclose(Jb[i], geometric_jacobian(robot, qs[i], link),
                                   rtol=0, atol=EXACT_ATOL)


@given(rows=random_dh_chain(), data=st.data())
def test_dh_chain_fk_and_jacobian(rows, data):
    robot = from_dh(rows)
    q = data.draw(states(robot)).q
    T = dh_forward(rows, q)
    err_fk = max(float(np.max(np.abs(link_pose(robot, q, f"link{i}") - T[i])))
                 for i in range(len(rows) + 1))
    record_error("dh_fk_vs_product_of_A", err_fk)
    assert err_fk < EXACT_ATOL * 10
    link = f"link{len(rows)}"
    J = geometric_jacobian(robot, q, link)
    err = float(np.max(np.abs(J - fd_jacobian(robot, q, link, np.zeros(3)))))
    record_error("jacobian_vs_fd_random_dh", err)
    assert err < FD_ATOL
    # REMINDER 1 with DH frames: column i is [z_{i-1} x (o_n - o_{i-1}); z_{i-1}].
    o_n = T[-1][:3, 3]
    for i, row in enumerate(rows):
        z, o = T[i][:3, 2], T[i][:3, 3]
        col = np.r_[np.cross(z, o_n - o), z] if row.kind == "revolute" else np.r_[z, 0, 0, 0]
        np.testing.assert_allclose(J[:, i], col, rtol=0, atol=EXACT_ATOL * 10)
