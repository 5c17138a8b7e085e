"""``spd_solve``: the compiled Cholesky solve against numpy's, and its refusals."""

from __future__ import annotations

import numpy as np
import pytest
from helpers.tolerances import EPS, rel_err
from hypothesis import given
from hypothesis import strategies as st

from mtr_dyn.dynamics.fast.spd_solve import spd_solve

# Two backward-stable Cholesky solves of the same system differ by ~cond(D) · n · eps
# relative; the drawn matrices have cond(D) ≤ 1e6 (eigenvalues in [1e-3, 1e3]), n ≤ 40.
SOLVE_RTOL_PER_COND = 64 * 40 * EPS


def _spd(rng: np.random.Generator, B: int, n: int) -> np.ndarray:
    Q, _ = np.linalg.qr(rng.normal(size=(B, n, n)))
    lam = 10.0 ** rng.uniform(-3, 3, size=(B, n))
    return np.einsum("bij,bj,bkj->bik", Q, lam, Q)


@given(st.integers(0, 2**32 - 1), st.integers(1, 5), st.integers(1, 40), st.integers(1, 7))
def test_compiled_equals_numpy(seed: int, B: int, n: int, m: int) -> None:
    pytest.importorskip("numba")
    rng = np.random.default_rng(seed)
    D, R = _spd(rng, B, n), rng.normal(size=(B, n, m))
    x = spd_solve(D, R, numba=True)
    y = spd_solve(D, R, numba=False)
    tol = SOLVE_RTOL_PER_COND * float(np.max(np.linalg.cond(D)))
    assert rel_err(x, y) <= tol
    assert rel_err(np.einsum("bij,bjk->bik", D, x), R) <= tol


@pytest.mark.parametrize("numba", [False, True])
def test_not_positive_definite_raises(numba: bool) -> None:
    if numba:
        pytest.importorskip("numba")
    D = np.stack([np.eye(3), np.diag([1.0, 0.0, 1.0]), np.diag([1.0, np.nan, 1.0])])
    for bad in (1, 2):
        with pytest.raises(np.linalg.LinAlgError):
            spd_solve(D[[0, bad]], np.ones((2, 3, 1)), numba=numba)
    np.testing.assert_array_equal(spd_solve(D[:1], np.ones((1, 3, 1)), numba=numba), 1.0)
