"""Pseudo-inverses: the Moore-Penrose conditions, the SVD form against the definition,
damped least squares, batches and refused input (manipulability:
tests/kinematics/test_singularity.py)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from helpers.matrices import condition, matrices
from helpers.strategies import bounded, record_error
from hypothesis import given

from mtr_dyn.errors import StateError
from mtr_dyn.kinematics.pseudoinverse import damped_pinv, pinv, pinv_definition

# O(1) matrices with condition number <= COND_MAX (helpers/matrices.py). Errors are
# norm-wise relative: the SVD pseudo-inverse is backward stable, so each Moore-Penrose
# identity holds to ~eps · cond (relative to ‖A‖ or ‖P‖ = 1/σ_min); the definition
# forms solve with JᵀJ or JJᵀ, whose condition number is cond², so they agree with the
# SVD form to ~eps · cond². RTOL_FACTOR covers the dimension (≤ 7) and the products.
RTOL_FACTOR = 64 * 7
EPS = float(np.finfo(float).eps)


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
    assert err <= RTOL_FACTOR * EPS * condition(A)


@given(matrices(full_rank=True))
def test_svd_and_definition_agree_at_full_rank(A):
    P = pinv(A)
    err = float(np.linalg.norm(P - pinv_definition(A)) / np.linalg.norm(P))
    record_error("pinv_svd_vs_definition", err)
    assert err <= RTOL_FACTOR * EPS * condition(A) ** 2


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
