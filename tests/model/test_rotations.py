"""``mtr_dyn.model.rotations`` against SciPy's ``Rotation`` (an independent
implementation with the same conventions: URDF rpy is SciPy's extrinsic "xyz",
quaternions scalar last), and the group laws the functions must keep."""

from __future__ import annotations

import math

import numpy as np
import pytest
from helpers.strategies import bounded
from hypothesis import given
from hypothesis import strategies as st

from mtr_dyn.errors import StateError
from mtr_dyn.model.rotations import (
    as_rotation,
    cross,
    log_map,
    matrix_from_axis_angle,
    matrix_from_quaternion,
    matrix_from_rpy,
    quaternion_exp,
    quaternion_from_matrix,
    quaternion_multiply,
    rotation_vector_from_matrix,
    skew,
)

Rotation = pytest.importorskip("scipy.spatial.transform").Rotation

# float64 products of O(1) trigonometric values: round-off ~1e-15; a swapped sign,
# order or convention is an O(1) error.
ATOL = 1e-12


def vectors(lo: float = -4.0, hi: float = 4.0):  # noqa: ANN201
    return st.tuples(bounded(lo, hi), bounded(lo, hi), bounded(lo, hi)).map(np.array)


def quaternions():  # noqa: ANN201
    """Unit quaternions (x, y, z, w), away from the zero vector before normalising."""
    q = st.tuples(*(bounded(-1.0, 1.0) for _ in range(4))).map(np.array)
    return q.filter(lambda v: np.linalg.norm(v) > 0.1).map(lambda v: v / np.linalg.norm(v))


@given(vectors(-math.pi, math.pi))
def test_rpy_is_scipys_extrinsic_xyz(rpy: np.ndarray) -> None:
    ref = Rotation.from_euler("xyz", rpy).as_matrix()
    np.testing.assert_allclose(matrix_from_rpy(rpy), ref, rtol=0, atol=ATOL)


@given(quaternions())
def test_quaternion_to_matrix_is_scipys_and_round_trips(quat: np.ndarray) -> None:
    R = matrix_from_quaternion(quat)
    np.testing.assert_allclose(R, Rotation.from_quat(quat).as_matrix(), rtol=0, atol=ATOL)
    back = quaternion_from_matrix(R)
    assert back[3] >= 0.0
    # q and −q are the same rotation: back is one of them (w = 0 leaves both).
    assert min(np.max(np.abs(back - quat)), np.max(np.abs(back + quat))) < 1e-10


@given(quaternions(), quaternions())
def test_the_product_of_quaternions_is_the_product_of_rotations(a, b) -> None:  # noqa: ANN001
    ab = quaternion_multiply(a, b)
    np.testing.assert_allclose(
        matrix_from_quaternion(ab),
        matrix_from_quaternion(a) @ matrix_from_quaternion(b),
        rtol=0,
        atol=ATOL,
    )


@given(vectors())
def test_exp_of_a_rotation_vector_is_scipys_and_log_inverts_it(w: np.ndarray) -> None:
    ref = Rotation.from_rotvec(w)
    quat = quaternion_exp(w)
    np.testing.assert_allclose(matrix_from_quaternion(quat), ref.as_matrix(), rtol=0, atol=ATOL)
    theta = float(np.linalg.norm(w))
    if 1e-3 < theta < math.pi - 1e-3:  # log is the inverse on angles in (0, π)
        np.testing.assert_allclose(log_map(ref.as_matrix()), w, rtol=0, atol=1e-9)


@given(vectors(-1.0, 1.0).filter(lambda a: np.linalg.norm(a) > 0.1), bounded(-6.0, 6.0))
def test_axis_angle_is_scipys(axis: np.ndarray, angle: float) -> None:
    a = axis / np.linalg.norm(axis)
    ref = Rotation.from_rotvec(a * angle).as_matrix()
    np.testing.assert_allclose(matrix_from_axis_angle(a, angle), ref, rtol=0, atol=ATOL)


def test_the_log_map_near_zero_and_at_pi() -> None:
    tiny = np.array([1e-9, -2e-9, 3e-9])
    np.testing.assert_allclose(log_map(Rotation.from_rotvec(tiny).as_matrix()), tiny, atol=1e-20)
    # A half turn about (1, 1, 0)/√2: the antisymmetric part is zero, the axis is not.
    a = np.array([1.0, 1.0, 0.0]) / math.sqrt(2.0)
    w = log_map(Rotation.from_rotvec(math.pi * a).as_matrix())
    assert abs(np.linalg.norm(w) - math.pi) < 1e-12
    np.testing.assert_allclose(np.abs(w) / math.pi, np.abs(a), atol=1e-12)


def test_batches_are_the_stack_of_single_results() -> None:
    rng = np.random.default_rng(3)
    rpy = rng.uniform(-3, 3, (2, 5, 3))
    R = matrix_from_rpy(rpy)
    assert R.shape == (2, 5, 3, 3)
    np.testing.assert_array_equal(R[1, 3], matrix_from_rpy(rpy[1, 3]))
    w = rotation_vector_from_matrix(R)
    assert w.shape == (2, 5, 3)
    np.testing.assert_allclose(w[1, 3], log_map(R[1, 3]), rtol=0, atol=1e-15)


@given(vectors(), vectors())
def test_skew_and_cross_are_the_cross_product(a: np.ndarray, b: np.ndarray) -> None:
    ref = np.cross(a, b)
    np.testing.assert_allclose(skew(a) @ b, ref, rtol=0, atol=1e-12)
    np.testing.assert_allclose(cross(a, b), ref, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(skew(a).T, -skew(a))


@pytest.mark.parametrize(
    ("R", "why"),
    [
        (np.diag([1.0, 1.0, -1.0]), "a reflection"),
        (2.0 * np.eye(3), "not orthonormal"),
        (np.zeros((3, 3)), "zero"),
    ],
)
def test_what_is_not_a_rotation_is_refused(R: np.ndarray, why: str) -> None:
    with pytest.raises(StateError, match="is not a rotation"):
        rotation_vector_from_matrix(R)


def test_a_rotation_within_the_tolerance_is_accepted_and_shapes_are_checked() -> None:
    R = Rotation.from_rotvec([0.1, 0.2, 0.3]).as_matrix().astype(np.float32)
    assert as_rotation(R).shape == (3, 3)
    with pytest.raises(StateError, match="expected"):
        as_rotation(np.eye(4))
    with pytest.raises(StateError, match="batch index"):
        as_rotation(np.stack([np.eye(3), -np.eye(3)]))
