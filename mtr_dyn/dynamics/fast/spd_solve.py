"""Live: ``X = D⁻¹ R`` for batches of symmetric positive definite D, by Cholesky.

The compiled loop of :mod:`mtr_dyn.compiled.kernels.linalg` when numba imports (same dispatch
rule as :mod:`mtr_dyn.dynamics.fast.dispatch`: ``MTR_DYN_NO_NUMBA=1`` or ``numba=False`` forces
numpy), else ``np.linalg.cholesky`` and two solves with the factor. Either way D is
factored once and no general LU of D is formed on the compiled path.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from mtr_dyn.compiled.numba_switch import use_numba

Array = NDArray[np.float64]


def spd_solve(D: Array, R: Array, *, numba: bool | None = None) -> Array:
    """``D⁻¹ R`` for D (B, n, n) SPD and R (B, n, m); units those of R over D's.

    Raises:
        numpy.linalg.LinAlgError: some D is not positive definite (the caller names
            the massless bodies, see :func:`mtr_dyn.dynamics.euler_lagrange.forward_dynamics`), or
            holds a value that is not finite.
    """
    if use_numba(numba):
        from mtr_dyn.compiled.kernels import linalg as _numba_linalg

        out = np.empty(R.shape)
        ok = np.empty(D.shape[0], dtype=np.int64)
        c = np.ascontiguousarray
        _numba_linalg.cholesky_solve_batch(c(D, dtype=float), c(R, dtype=float), out, ok)
        if not np.all(ok):
            raise np.linalg.LinAlgError("Matrix is not positive definite")
        return out
    if not np.all(np.isfinite(D)):  # LAPACK's Cholesky passes NaN through silently
        raise np.linalg.LinAlgError("Matrix is not finite")
    L = np.linalg.cholesky(D)
    return np.linalg.solve(np.swapaxes(L, -1, -2), np.linalg.solve(L, R))
