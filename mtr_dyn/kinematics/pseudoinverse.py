"""Moore-Penrose pseudo-inverses of Jacobians, batched over leading axes (..., m, n).

Lecture REMINDER 5 writes the SVD form as ``Uᵀ Σ⁺ V``; with ``J = U Σ Vᵀ`` the
pseudo-inverse is ``J⁺ = V Σ⁺ Uᵀ`` (ERRATA 2), which also fits a non-square J. The
"from the definition" form ``(JᵀJ)⁻¹Jᵀ`` is the left inverse and needs full column
rank; a redundant arm needs the right inverse ``Jᵀ(JJᵀ)⁻¹`` (ERRATA 3).

Every function refuses (StateError) a J that is not a finite real array, a
tolerance outside [0, 1), and a result that would overflow; none raises numpy's
own errors.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from mtr_dyn.errors import StateError
from mtr_dyn.model.state import finite_result, real_array, real_scalar

Array = NDArray[np.float64]

# Relative singular-value cut-off: Jacobians computed in double precision carry
# ~1e-15 σ_max of round-off; 1e-10 σ_max treats values within five decades of that
# as zero while staying far below any physically meaningful manipulability.
DEFAULT_RTOL = 1e-10


def as_matrices(J: object, what: str = "J") -> Array:
    """``J`` as a finite real float array of shape (..., m, n); StateError otherwise."""
    arr = real_array(J, what)
    if arr.ndim < 2 or 0 in arr.shape[-2:]:
        raise StateError(f"{what} has shape {arr.shape}; expected (..., m, n) with m, n >= 1")
    return arr


def relative_tolerance(rtol: object, name: str = "rtol") -> float:
    """A singular-value cut-off as a fraction of σ_max: a real number in [0, 1)."""
    r = real_scalar(rtol, name)
    if not 0.0 <= r < 1.0:
        raise StateError(f"{name} = {r!r}; expected a fraction of σ_max in [0, 1)")
    return r


def _t(A: Array) -> Array:
    return np.swapaxes(A, -1, -2)


def _batch_index(mask: Array) -> str:
    idx = tuple(int(i) for i in np.argwhere(np.atleast_1d(mask))[0])
    return f" at batch index {idx}" if np.ndim(mask) else ""


def _exponent(A: Array, lam: Array | None = None) -> Array:
    """Per matrix, ``e`` with ``max |A_ij| (and λ) = f 2^e``, f in [0.5, 1): scaling by
    ``2^-e`` is exact in floating point and brings every entry to at most 1, so no
    square below can overflow or underflow on its own."""
    big = np.max(np.abs(A), axis=(-2, -1))
    if lam is not None:
        big = np.maximum(big, lam)
    return np.frexp(big)[1]


def _scaled(A: Array, exponent: Array) -> Array:
    return np.ldexp(A, -exponent[..., None, None])


def pinv(J: object, rtol: float = DEFAULT_RTOL) -> Array:
    """``J⁺ = V Σ⁺ Uᵀ`` (..., n, m) with ``σ⁺ = 1/σ`` for ``σ > rtol σ_max``, else 0.

    Satisfies the four Moore-Penrose conditions for any J, rank-deficient included.
    """
    A = as_matrices(J)
    r = relative_tolerance(rtol)
    U, s, Vt = np.linalg.svd(A, full_matrices=False)
    cutoff = r * s[..., :1]
    with np.errstate(over="ignore", invalid="ignore"):  # 1/σ of a subnormal σ: caught below
        s_inv = np.where(s > cutoff, 1.0 / np.where(s > cutoff, s, 1.0), 0.0)
        out = (_t(Vt) * s_inv[..., None, :]) @ _t(U)
    return finite_result(out, "pinv", None, J=A)


def pinv_definition(J: object, rtol: float = DEFAULT_RTOL) -> Array:
    """Pseudo-inverse from the definition (ERRATA 3), (..., n, m).

    * m >= n (full column rank): left inverse ``(JᵀJ)⁻¹ Jᵀ``;
    * m < n (full row rank, redundant arm): right inverse ``Jᵀ (JJᵀ)⁻¹``.

    J is first scaled by a power of two to entries of at most 1 (exact in floating
    point), so ``JᵀJ`` neither underflows (J = 1e-300 I) nor overflows; the result
    is scaled back, equal bit for bit to the unscaled formula where that works.

    Raises:
        StateError: if ``σ_min <= rtol σ_max`` for some matrix of the batch (the
            inverse of ``JᵀJ`` or ``JJᵀ`` does not exist or is meaningless).
    """
    A = as_matrices(J)
    r = relative_tolerance(rtol)
    m, n = A.shape[-2:]
    exponent = _exponent(A)
    As = _scaled(A, exponent)
    s = np.linalg.svd(As, compute_uv=False)
    bad = s[..., -1] <= r * s[..., 0]
    if np.any(bad):
        idx = np.argwhere(np.atleast_1d(bad))[0]
        ratio = np.atleast_1d(s[..., -1] / np.where(s[..., 0] > 0, s[..., 0], 1.0))[tuple(idx)]
        raise StateError(
            f"J ({m}x{n}) is rank deficient{_batch_index(bad)}: "
            f"σ_min/σ_max = {ratio:.3g} <= rtol {r:g}; use pinv (SVD) or damped_pinv"
        )
    try:
        if m >= n:
            out = np.linalg.solve(_t(As) @ As, _t(As))
        else:
            out = _t(np.linalg.solve(As @ _t(As), As))
    except np.linalg.LinAlgError:  # only with rtol ~ 0: σ_min² below round-off of σ_max²
        raise StateError(
            f"J ({m}x{n}): the Gram matrix of the definition is singular in double "
            f"precision (rtol {r:g}); use pinv (SVD)"
        ) from None
    with np.errstate(over="ignore"):
        out = _scaled(out, exponent)
    return finite_result(out, "pinv_definition", None, J=A)


def _damping(damping: object, batch: tuple[int, ...]) -> Array:
    lam = real_array(damping, "damping")
    if np.any(lam < 0):
        raise StateError(f"damping must be >= 0, got {damping!r}")
    try:
        fits = np.broadcast_shapes(lam.shape, batch) == batch
    except ValueError:
        fits = False
    if not fits:
        raise StateError(
            f"damping has shape {lam.shape}; expected one number or the batch shape {batch} of J"
        )
    return lam


def damped_pinv(J: object, damping: object) -> Array:
    """Damped least squares ``Jᵀ (J Jᵀ + λ² I)⁻¹`` (..., n, m); λ scalar or (...,).

    Bounded near singularities: each σ maps to ``σ / (σ² + λ²)`` (at most 1/(2λ)).
    ``G = J Jᵀ + λ² I`` must be invertible: its eigenvalue ratio
    ``(σ_m² + λ²) / (σ_max² + λ²)`` (σ_m the m-th singular value, 0 when m > n)
    must exceed ``DEFAULT_RTOL²``, the cut-off :func:`pinv_definition` applies to
    ``J Jᵀ``; so λ = 0 needs full row rank, as the right inverse does.

    Raises:
        StateError: a negative or wrongly shaped damping, or a G that is singular.
    """
    A = as_matrices(J)
    lam = _damping(damping, A.shape[:-2])
    m, n = A.shape[-2:]
    # Jᵀ(JJᵀ + λ²I)⁻¹ is homogeneous of degree -1 in (J, λ): evaluate it scaled.
    exponent = _exponent(A, lam)
    As, lam_s = _scaled(A, exponent), np.ldexp(lam, -exponent)
    s = np.linalg.svd(As, compute_uv=False)
    s_m = s[..., m - 1] if m <= n else np.zeros(A.shape[:-2])
    lam2 = lam_s**2
    bad = s_m**2 + lam2 <= DEFAULT_RTOL**2 * (s[..., 0] ** 2 + lam2)
    if np.any(bad):
        raise StateError(
            f"J ({m}x{n}) is rank deficient{_batch_index(bad)} and the damping is "
            f"{float(np.broadcast_to(lam, bad.shape)[bad].flat[0])!r}: J Jᵀ + λ² I is "
            "singular; use λ > 0 (about 1e-3 of σ_max or more) or pinv (SVD)"
        )
    G = As @ _t(As) + lam2[..., None, None] * np.eye(m)
    with np.errstate(over="ignore", under="ignore"):
        out = _scaled(_t(np.linalg.solve(G, As)), exponent)
    return finite_result(out, "damped_pinv", None, J=A, damping=lam)
