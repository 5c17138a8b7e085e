"""Pseudo-inverses (Moore-Penrose conditions, SVD vs definition) and manipulability."""

from __future__ import annotations

import math

import numpy as np
import pytest
from helpers.strategies import bounded, record_error, robots, states
from hypothesis import assume, given
from hypothesis import strategies as st

from mtr_dyn.errors import StateError
from mtr_dyn.kinematics.jacobian import geometric_jacobian
from mtr_dyn.kinematics.pseudoinverse import damped_pinv, pinv, pinv_definition
from mtr_dyn.kinematics.singularity import (
    condition_number,
    manipulability,
    singular_directions,
    wrist_singular,
)

# O(1) matrices with condition number <= COND_MAX (on their nonzero part). Errors are
# norm-wise relative: the SVD pseudo-inverse is backward stable, so each Moore-Penrose
# identity holds to ~eps · cond (relative to ‖A‖ or ‖P‖ = 1/σ_min); the definition
# forms solve with JᵀJ or JJᵀ, whose condition number is cond², so they agree with the
# SVD form to ~eps · cond². RTOL_FACTOR covers the dimension (≤ 7) and the products.
COND_MAX = 1e3
RTOL_FACTOR = 64 * 7
EPS = float(np.finfo(float).eps)
EXACT_ATOL = 1e-10


def _cond(A: np.ndarray) -> float:
    s = np.linalg.svd(A, compute_uv=False)
    nz = s[s > 1e-9 * max(s[0], 1e-300)] if s.size else s
    return float(nz[0] / nz[-1]) if nz.size else 1.0


@st.composite
def matrices(draw, full_rank=False):
    """(m, n) with m, n in 1..7, rank r <= min(m, n) (a product X Y), entries in ±1."""
    m, n = draw(st.integers(1, 7)), draw(st.integers(1, 7))
    r = min(m, n) if full_rank else draw(st.integers(0, min(m, n)))
    X = np.array(draw(st.lists(bounded(-1, 1), min_size=m * r, max_size=m * r))).reshape(m, r)
    Y = np.array(draw(st.lists(bounded(-1, 1), min_size=r * n, max_size=r * n))).reshape(r, n)
    A = X @ Y if r else np.zeros((m, n))
    s = np.linalg.svd(A, compute_uv=False)
    nz = s[s > 1e-9 * max(s[0], 1e-300)]
    # O(1) scale (σ_max >= 0.1) and bounded conditioning on the nonzero part.
    assume(nz.size == r and (r == 0 or (nz[0] >= 0.1 and nz[0] / nz[-1] < COND_MAX)))
    return A


@given(matrices())
def test_moore_penrose_conditions(A):
    P = pinv(A)
    nA, nP = max(np.linalg.norm(A), 1e-300), max(np.linalg.norm(P), 1e-300)
    errs = [
        np.linalg.norm(A @ P @ A - A) / nA,
        np.linalg.norm(P @ A @ P - P) / nP,
        np.linalg.norm((A @ P).T - A @ P),  # A P and P A are projections: norm ~ 1
        np.linalg.norm((P @ A).T - P @ A),
    ]
    err = float(max(errs))
    record_error("moore_penrose_conditions", err)
    assert err <= RTOL_FACTOR * EPS * _cond(A)


@given(matrices(full_rank=True))
def test_svd_and_definition_agree_at_full_rank(A):
    P = pinv(A)
    err = float(np.linalg.norm(P - pinv_definition(A)) / np.linalg.norm(P))
    record_error("pinv_svd_vs_definition", err)
    assert err <= RTOL_FACTOR * EPS * _cond(A) ** 2


@given(matrices(full_rank=True), bounded(1e-3, 1.0))
def test_damped_pinv(A, lam):
    n, m = A.shape[1], A.shape[0]
    G_left = A.T @ A + lam**2 * np.eye(n)
    left = np.linalg.solve(G_left, A.T)  # same matrix, other side
    # Two solves of systems with condition numbers up to (σ_max² + λ²)/λ²: each is
    # accurate to ~cond·eps relative (norm-wise), so the bound scales with both.
    cond = np.linalg.cond(G_left) + np.linalg.cond(A @ A.T + lam**2 * np.eye(m))
    err = np.linalg.norm(damped_pinv(A, lam) - left) / np.linalg.norm(left)
    assert err <= 64 * np.finfo(float).eps * cond
    if m <= n:  # λ = 0 is the right inverse Jᵀ (J Jᵀ)⁻¹: its solve has cond(J)²
        P = pinv(A)
        err = np.linalg.norm(damped_pinv(A, 0.0) - P) / np.linalg.norm(P)
        assert err <= 64 * np.finfo(float).eps * np.linalg.cond(A) ** 2


def test_definition_rejects_rank_deficiency_and_shapes():
    with pytest.raises(StateError, match="rank deficient"):
        pinv_definition(np.array([[1.0, 2.0], [2.0, 4.0]]))
    with pytest.raises(StateError, match="rank deficient"):
        pinv_definition(np.stack([np.eye(3), np.diag([1.0, 1.0, 0.0])]))
    with pytest.raises(StateError):
        pinv(np.array([1.0, 2.0]))
    with pytest.raises(StateError):
        pinv(np.array([[1.0, math.nan]]))
    with pytest.raises(StateError):
        damped_pinv(np.eye(2), -1.0)


def test_batched_pinv_equals_loop():
    rng = np.random.default_rng(7)
    A = rng.normal(size=(2, 3, 4, 6))
    P = pinv(A)
    for i in range(2):
        for j in range(3):
            np.testing.assert_allclose(P[i, j], np.linalg.pinv(A[i, j]), rtol=0, atol=1e-12)
    np.testing.assert_allclose(damped_pinv(A, np.full((2, 3), 0.1))[1, 2],
                               damped_pinv(A[1, 2], 0.1), rtol=0, atol=1e-14)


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
