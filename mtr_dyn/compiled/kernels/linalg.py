"""Live: compiled batched Cholesky solves (numba): ``X = D⁻¹ R`` per state, D symmetric
positive definite, without a general LU (issue 15: "never ``np.linalg.solve`` on an
SPD matrix").

``D = L Lᵀ`` (Cholesky–Banachiewicz, lower triangle only, n³/6 multiply-adds), then
``L Y = R`` and ``Lᵀ X = Y`` by substitution: n³/3 + n² m in all, against numpy's
per-matrix LU of a batched ``solve`` (2n³/3 + 2 n² m) and its per-matrix dispatch.
Strict IEEE arithmetic, as :mod:`mtr_dyn.compiled.kernels.common`. Imported lazily, only when
numba is installed; arrays C-contiguous float64.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from mtr_dyn.compiled.kernels.common import FAST


@njit(cache=True, nogil=True, fastmath=FAST)
def cholesky_solve_batch(D, R, out, ok):
    """``out[s] = D[s]⁻¹ R[s]`` (B, n, m); ``ok[s] = 0`` where D[s] is not positive
    definite (a pivot ≤ 0 or not finite: ``out[s]`` is then left unset)."""
    B, n = D.shape[0], D.shape[1]
    m = R.shape[2]
    L = np.empty((n, n))
    for s in range(B):
        Ds = D[s]
        good = True
        for i in range(n):
            for j in range(i + 1):
                x = Ds[i, j]
                for k in range(j):
                    x -= L[i, k] * L[j, k]
                if i == j:
                    if not (x > 0.0) or not math.isfinite(x):
                        good = False
                        break
                    L[i, i] = math.sqrt(x)
                else:
                    L[i, j] = x / L[j, j]
            if not good:
                break
        ok[s] = 1 if good else 0
        if not good:
            continue
        X = out[s]
        Rs = R[s]
        # L y = r, then Lᵀ x = y, a row of all m right-hand sides at a time (contiguous).
        for i in range(n):
            for c in range(m):
                X[i, c] = Rs[i, c]
            for k in range(i):
                lik = L[i, k]
                for c in range(m):
                    X[i, c] -= lik * X[k, c]
            for c in range(m):
                X[i, c] /= L[i, i]
        for i in range(n - 1, -1, -1):
            for k in range(i + 1, n):
                lki = L[k, i]
                for c in range(m):
                    X[i, c] -= lki * X[k, c]
            for c in range(m):
                X[i, c] /= L[i, i]
