"""Moore-Penrose pseudo-inverses of Jacobians, batched over leading axes (..., m, n).

Lecture REMINDER 5 writes the SVD form as ``Uᵀ Σ⁺ V``; with ``J = U Σ Vᵀ`` the
pseudo-inverse is ``J⁺ = V Σ⁺ Uᵀ`` (ERRATA 2), which also fits a non-square J. The
"from the definition" form ``(JᵀJ)⁻¹Jᵀ`` is the left inverse and needs full column
rank; a redundant arm needs the right inverse ``Jᵀ(JJᵀ)⁻¹`` (ERRATA 3).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from .errors import StateError

Array = NDArray[np.float64]

# Relative singular-value cut-off: Jacobians computed in double precision carry
# ~1e-15 σ_max of round-off; 1e-10 σ_max treats values within five decades of that
# as zero while staying far below any physically meaningful manipulability.
DEFAULT_RTOL = 1e-10


def as_matrices(J: object, what: str = "J") -> Array:
    """``J`` as a finite float array of shape (..., m, n); StateError otherwise."""
    try:
        arr = np.asarray(J, dtype=float)
    except (TypeError, ValueError):
        raise StateError(f"{what} is not numeric") from None
    if arr.ndim < 2 or 0 in arr.shape[-2:]:
        raise StateError(f"{what} has shape {arr.shape}; expected (..., m, n) with m, n >= 1")
    if not np.all(np.isfinite(arr)):
        raise StateError(f"{what} has non-finite entries")
    return arr


def _t(A: Array) -> Array:
    return np.swapaxes(A, -1, -2)


def pinv(J: object, rtol: float = DEFAULT_RTOL) -> Array:
    """``J⁺ = V Σ⁺ Uᵀ`` (..., n, m) with ``σ⁺ = 1/σ`` for ``σ > rtol σ_max``, else 0.

    Satisfies the four Moore-Penrose conditions for any J, rank-deficient included.
    """
    A = as_matrices(J)
    U, s, Vt = np.linalg.svd(A, full_matrices=False)
    cutoff = rtol * s[..., :1]
    s_inv = np.where(s > cutoff, 1.0 / np.where(s > cutoff, s, 1.0), 0.0)
    return (_t(Vt) * s_inv[..., None, :]) @ _t(U)


def pinv_definition(J: object, rtol: float = DEFAULT_RTOL) -> Array:
    """Pseudo-inverse from the definition (ERRATA 3), (..., n, m).

    * m >= n (full column rank): left inverse ``(JᵀJ)⁻¹ Jᵀ``;
    * m < n (full row rank, redundant arm): right inverse ``Jᵀ (JJᵀ)⁻¹``.

    Raises:
        StateError: if ``σ_min <= rtol σ_max`` for some matrix of the batch (the
            inverse of ``JᵀJ`` or ``JJᵀ`` does not exist or is meaningless).
    """
    A = as_matrices(J)
    m, n = A.shape[-2:]
    s = np.linalg.svd(A, compute_uv=False)
    bad = s[..., -1] <= rtol * s[..., 0]
    if np.any(bad):
        idx = np.argwhere(np.atleast_1d(bad))[0]
        ratio = np.atleast_1d(s[..., -1] / np.where(s[..., 0] > 0, s[..., 0], 1.0))[tuple(idx)]
        raise StateError(
            f"J ({m}x{n}) is rank deficient at batch index {tuple(int(i) for i in idx)}: "
            f"σ_min/σ_max = {ratio:.3g} <= rtol {rtol:g}; use pinv (SVD) or damped_pinv"
        )
    if m >= n:
        return np.linalg.solve(_t(A) @ A, _t(A))
    return _t(np.linalg.solve(A @ _t(A), A))


def damped_pinv(J: object, damping: object) -> Array:
    """Damped least squares ``Jᵀ (J Jᵀ + λ² I)⁻¹`` (..., n, m); λ scalar or (...,).

    Bounded near singularities: each σ maps to ``σ / (σ² + λ²)`` (at most 1/(2λ)).
    """
    A = as_matrices(J)
    lam = np.asarray(damping, dtype=float)
    if not np.all(np.isfinite(lam)) or np.any(lam < 0):
        raise StateError(f"damping must be finite and >= 0, got {damping!r}")
    m = A.shape[-2]
    G = A @ _t(A) + (lam**2)[..., None, None] * np.eye(m)
    return _t(np.linalg.solve(G, A))
