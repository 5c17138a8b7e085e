"""The batched Cholesky solve (mtr_dyn.compiled.kernels.linalg), called as
``spd_solve`` calls it, against numpy.linalg.

The backward error of a Cholesky solve is ≤ c n eps ‖D‖ ‖x‖ (Higham, Thm 10.4), so the
forward error relative to ‖x‖ is ≤ c n eps cond(D); both routes carry it. 8 eps per dof
and unit of condition number leaves a wide margin for c.
"""

from __future__ import annotations

import numpy as np
import pytest
from helpers.kernel_cases import case, numpy_D, states
from helpers.tolerances import EPS, rel_err

pytest.importorskip("numba")

from mtr_dyn.compiled.kernels import linalg  # noqa: E402

SOLVE_RTOL_PER_DOF_COND = 8 * EPS


def _solve(D: np.ndarray, R: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    out = np.empty(R.shape)
    ok = np.empty(D.shape[0], dtype=np.int64)
    linalg.cholesky_solve_batch(np.ascontiguousarray(D), np.ascontiguousarray(R), out, ok)
    return out, ok


def _spd(rng: np.random.Generator, B: int, n: int) -> np.ndarray:
    A = rng.normal(size=(B, n, n))
    return A @ np.swapaxes(A, 1, 2) + n * np.eye(n)


@pytest.mark.parametrize("n, m", [(1, 1), (3, 2), (9, 1), (20, 5)])
def test_solve_equals_numpy(n: int, m: int) -> None:
    rng = np.random.default_rng(n)
    D = _spd(rng, 4, n)
    R = rng.normal(size=(4, n, m))
    X, ok = _solve(D, R)
    assert ok.tolist() == [1] * 4
    ref = np.linalg.solve(D, R)
    for s in range(4):
        tol = SOLVE_RTOL_PER_DOF_COND * n * np.linalg.cond(D[s])
        assert rel_err(X[s], ref[s]) <= tol
        assert rel_err(D[s] @ X[s], R[s]) <= tol  # the residual, by numpy's product


@pytest.mark.parametrize("name", ["panda", "tree_floating"])
def test_solve_with_a_robot_D(name: str) -> None:
    """The use in terms.evaluate: q̈ = D⁻¹ (τ − b) with one right-hand side."""
    robot = case(name)
    q, _, a = states(robot, 3, 5)
    D = numpy_D(robot, q)
    X, ok = _solve(D, a[..., None])
    assert ok.all()
    for s in range(3):
        tol = SOLVE_RTOL_PER_DOF_COND * robot.nv * np.linalg.cond(D[s])
        assert rel_err(X[s, :, 0], np.linalg.solve(D[s], a[s])) <= tol


def test_not_positive_definite_or_not_finite_is_flagged_per_state() -> None:
    rng = np.random.default_rng(9)
    D = _spd(rng, 4, 4)
    D[1] = -D[1]  # negative definite: first pivot ≤ 0
    D[2, 3, 3] = -100.0  # indefinite: a late pivot ≤ 0
    D[3, 0, 0] = np.nan
    X, ok = _solve(D, rng.normal(size=(4, 4, 1)))
    assert ok.tolist() == [1, 0, 0, 0]
    for s in (1, 2):
        with pytest.raises(np.linalg.LinAlgError):
            np.linalg.cholesky(D[s])
