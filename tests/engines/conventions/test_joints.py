"""engines/conventions/joints.py: θ <-> (cos θ, sin θ), the quaternion orders and the
rotation matrix of a quaternion, each against an independent construction."""

from __future__ import annotations

import numpy as np
import pytest

from mtr_dyn.engines.conventions.joints import (
    angle_from_cos_sin,
    cos_sin_from_angle,
    matrix_from_quat_xyzw,
    quat_wxyz_from_xyzw,
    quat_xyzw_from_matrix,
    quat_xyzw_from_wxyz,
)

RNG = np.random.default_rng(20240611)


def _unit_quats(n: int) -> np.ndarray:
    q = RNG.normal(size=(n, 4))
    return q / np.linalg.norm(q, axis=1, keepdims=True)


def _axis_angle(axis: np.ndarray, angle: float) -> np.ndarray:
    """Rodrigues: R = I + sin θ K + (1 − cos θ) K²."""
    x, y, z = axis / np.linalg.norm(axis)
    K = np.array([[0, -z, y], [z, 0, -x], [-y, x, 0]])
    return np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * K @ K


def test_angle_round_trip_within_minus_pi_pi() -> None:
    for theta in np.linspace(-np.pi + 1e-9, np.pi, 37):
        cs = cos_sin_from_angle(theta)
        assert cs @ cs == pytest.approx(1.0)
        assert angle_from_cos_sin(cs) == pytest.approx(theta, abs=1e-12)
    # Angles outside (-π, π] come back wrapped.
    assert angle_from_cos_sin(cos_sin_from_angle(3 * np.pi / 2)) == pytest.approx(-np.pi / 2)


def test_quaternion_orders_round_trip_and_move_w() -> None:
    q = np.array([0.1, 0.2, 0.3, 0.9])
    assert quat_wxyz_from_xyzw(q).tolist() == [0.9, 0.1, 0.2, 0.3]
    for q in _unit_quats(10):
        assert np.array_equal(quat_xyzw_from_wxyz(quat_wxyz_from_xyzw(q)), q)


def test_matrix_of_an_axis_angle_quaternion_is_rodrigues() -> None:
    for _ in range(10):
        axis = RNG.normal(size=3)
        axis /= np.linalg.norm(axis)
        angle = RNG.uniform(-np.pi, np.pi)
        q = np.r_[np.sin(angle / 2) * axis, np.cos(angle / 2)]
        np.testing.assert_allclose(matrix_from_quat_xyzw(q), _axis_angle(axis, angle),
                                   atol=1e-14)


def test_matrix_is_a_rotation_and_ignores_the_scale() -> None:
    for q in _unit_quats(20):
        R = matrix_from_quat_xyzw(q)
        np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-14)
        assert np.linalg.det(R) == pytest.approx(1.0)
        np.testing.assert_allclose(matrix_from_quat_xyzw(3.7 * q), R, atol=1e-14)
        np.testing.assert_allclose(matrix_from_quat_xyzw(-q), R, atol=1e-14)  # double cover


def test_matrix_of_a_hamilton_product_is_the_matrix_product() -> None:
    def mul(a, b):  # (x, y, z, w) Hamilton product
        av, aw, bv, bw = a[:3], a[3], b[:3], b[3]
        return np.r_[aw * bv + bw * av + np.cross(av, bv), aw * bw - av @ bv]

    a, b = _unit_quats(2)
    np.testing.assert_allclose(matrix_from_quat_xyzw(mul(a, b)),
                               matrix_from_quat_xyzw(a) @ matrix_from_quat_xyzw(b), atol=1e-14)


def test_quaternion_of_matrix_round_trip_with_w_nonnegative() -> None:
    quats = list(_unit_quats(50))
    # Each branch of Shepperd's method: near-identity and the three half turns.
    quats += [np.array([0, 0, 0, 1.0]), np.array([1.0, 0, 0, 1e-3]),
              np.array([0, 1.0, 0, 1e-3]), np.array([0, 0, 1.0, 1e-3])]
    for q in quats:
        q = q / np.linalg.norm(q)
        back = quat_xyzw_from_matrix(matrix_from_quat_xyzw(q))
        assert back[3] >= 0
        np.testing.assert_allclose(back, q if q[3] >= 0 else -q, atol=1e-12)
