"""engines/conventions/pinocchio.py: our layout <-> Pinocchio's on hand-built layouts
(free flyer, joints stored elsewhere, a continuous joint as (cos, sin), a ball joint)."""

from __future__ import annotations

import numpy as np

from mtr_dyn.engines.conventions.joints import matrix_from_quat_xyzw
from mtr_dyn.engines.conventions.pinocchio import (
    PinocchioLayout,
    ours_from_pin_jacobian,
    ours_from_pin_matrix,
    ours_from_pin_vector,
    pin_from_ours_vector,
    pin_q_from_ours,
    pin_root_pose_from_ours,
)

RNG = np.random.default_rng(11)

# Ours: free flyer, a (revolute), b (continuous), c (ball): nv 6 + 1 + 1 + 3 = 11.
# Pinocchio: q [p, quat, c (4), b (cos, sin), a], v [base, c (3), b, a].
LAY = PinocchioLayout(
    floating=True, joint_names=("a", "b", "c"), idx_q=(13, 11, 7), idx_v=(10, 9, 6),
    continuous=(False, True, False), nq=14, nv=11, ball=(False, False, True),
)


def _rotation() -> np.ndarray:
    quat = RNG.normal(size=4)
    return matrix_from_quat_xyzw(quat / np.linalg.norm(quat))


def _q() -> np.ndarray:
    quat, ball = RNG.normal(size=4), RNG.normal(size=4)
    return np.r_[RNG.normal(size=3), quat / np.linalg.norm(quat), RNG.normal(), 2.5,
                 ball / np.linalg.norm(ball)]


def test_q_puts_each_joint_at_its_index() -> None:
    q = _q()
    q_pin = pin_q_from_ours(q, LAY)
    np.testing.assert_allclose(q_pin[:7], q[:7], rtol=1e-15)  # the same base convention
    assert q_pin[13] == q[7]
    np.testing.assert_allclose(q_pin[11:13], [np.cos(2.5), np.sin(2.5)])
    np.testing.assert_allclose(q_pin[7:11], q[9:13], rtol=1e-15)


def test_a_custom_cos_sin_is_used_for_continuous_joints() -> None:
    q_pin = pin_q_from_ours(_q(), LAY, cos_sin=lambda t: np.array([7.0, 8.0]))
    assert q_pin[11:13].tolist() == [7.0, 8.0]


def test_root_pose_composes_back_to_our_pose() -> None:
    # Pinocchio places the base at T_root · T_joint(q): composing the result with the
    # root placement must give our world pose back.
    for _ in range(5):
        R_wb, p_w = _rotation(), RNG.normal(size=3)
        R_root, p_root = _rotation(), RNG.normal(size=3)
        p_q, R_q = pin_root_pose_from_ours(p_w, R_wb, R_root, p_root)
        np.testing.assert_allclose(R_root @ R_q, R_wb, atol=1e-14)
        np.testing.assert_allclose(p_root + R_root @ p_q, p_w, atol=1e-14)


def test_q_through_a_root_placement_gives_its_base_pose() -> None:
    q = _q()
    R_root, p_root = _rotation(), RNG.normal(size=3)
    q_pin = pin_q_from_ours(q, LAY, R_root, p_root)
    R_q = matrix_from_quat_xyzw(q_pin[3:7])
    np.testing.assert_allclose(R_root @ R_q, matrix_from_quat_xyzw(q[3:7]), atol=1e-14)
    np.testing.assert_allclose(p_root + R_root @ q_pin[:3], q[:3], atol=1e-14)


def test_vector_round_trips_and_matrix_is_the_permuted_block() -> None:
    x = RNG.normal(size=LAY.nv)
    np.testing.assert_array_equal(ours_from_pin_vector(pin_from_ours_vector(x, LAY), LAY), x)
    x_pin = pin_from_ours_vector(x, LAY)
    assert x_pin[10] == x[6] and x_pin[9] == x[7] and x_pin[6:9].tolist() == x[8:11].tolist()
    # A quadratic form does not care about the order: vᵀ M v is the same in both.
    A = RNG.normal(size=(LAY.nv, LAY.nv))
    M_pin = A @ A.T
    M = ours_from_pin_matrix(M_pin, LAY)
    assert np.isclose(x @ M @ x, x_pin @ M_pin @ x_pin)
    J_pin = RNG.normal(size=(6, LAY.nv))
    np.testing.assert_allclose(ours_from_pin_jacobian(J_pin, LAY) @ x, J_pin @ x_pin)


def test_a_one_column_jacobian_handed_back_as_a_vector_is_restored() -> None:
    lay = PinocchioLayout(False, ("a",), (0,), (0,), (False,), 1, 1)
    J = ours_from_pin_jacobian(np.arange(6.0), lay)
    assert J.shape == (6, 1) and J[:, 0].tolist() == list(range(6))
