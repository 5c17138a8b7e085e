"""Manipulability, condition number, singular directions and the wrist singularity
(pseudo-inverses: tests/kinematics/test_pseudoinverse.py)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from helpers.matrices import matrices
from helpers.strategies import record_error, robots, states
from hypothesis import given
from hypothesis import strategies as st

from mtr_dyn.kinematics.jacobian import geometric_jacobian
from mtr_dyn.kinematics.singularity import (
    condition_number,
    manipulability,
    singular_directions,
    wrist_singular,
)

# Two exact routes (Π σ against √det, |det|) on O(1) matrices: round-off ~1e-15.
EXACT_ATOL = 1e-10


@given(matrices())
def test_manipulability_is_product_of_singular_values(A):
    m, n = A.shape
    s = np.linalg.svd(A, compute_uv=False)
    mu = manipulability(A)
    if m <= n:
        # Compare μ² with det(J Jᵀ): at rank deficiency det is ~eps, whose square
        # root (~1e-8) would measure the reference's round-off, not μ's.
        err = abs(mu - np.prod(s)) + abs(mu**2 - np.linalg.det(A @ A.T))
        record_error("manipulability_prod_sigma_vs_sqrt_det", err)
        assert err < EXACT_ATOL
    else:
        assert mu == 0.0
        assert abs(manipulability(A, "nonzero") ** 2 - np.linalg.det(A.T @ A)) < EXACT_ATOL
    if m == n:
        assert abs(manipulability(A, "det") - abs(np.linalg.det(A))) < EXACT_ATOL


@given(st.data())
def test_manipulability_of_random_robot_jacobians(data):
    robot, _ = data.draw(robots(max_bodies=9))
    q = data.draw(states(robot)).q
    J = geometric_jacobian(robot, q, robot.link_names[-1])
    s = np.linalg.svd(J, compute_uv=False)
    if robot.nv >= 6:
        det = np.linalg.det(J @ J.T)
        err = abs(manipulability(J) ** 2 - det) / max(1.0, abs(det))
        record_error("manipulability_robot_J_rel", err)
        assert err < EXACT_ATOL
    else:
        assert manipulability(J) == 0.0
        assert abs(manipulability(J, "nonzero") - np.prod(s)) <= 1e-12 * max(1.0, np.prod(s))
    cn = condition_number(J)
    assert cn >= 1.0 or not np.isfinite(cn)


def test_singular_directions_and_condition_number():
    J = np.array([[1.0, 0.0, 0.0], [0.0, 1e-14, 0.0]])  # 2x3: one lost direction, 2 null
    d = singular_directions(J)
    np.testing.assert_allclose(np.abs(d.task_directions()[:, 0]), [0, 1], atol=1e-15)
    assert d.null_motions().shape == (3, 2)
    np.testing.assert_allclose(J @ d.null_motions(), 0, atol=1e-13)
    assert condition_number(np.diag([2.0, 0.5])) == pytest.approx(4.0)
    assert condition_number(np.diag([1.0, 0.0])) == math.inf
    batch = singular_directions(np.stack([np.eye(2), np.diag([1.0, 0.0])]))
    assert batch.lost_task.tolist() == [[False, False], [False, True]]
    tall = singular_directions(np.ones((3, 1)))
    assert tall.lost_task.tolist() == [False, True, True]


def test_wrist_singular():
    assert wrist_singular(np.array([0.0, math.pi, -math.pi, 0.3])).tolist() == [
        True, True, True, False]
