"""Named tolerances shared by the tests, each with the reason for its size.

Every comparison is relative and norm-wise: ``err = ‖a − b‖ / max(‖b‖, floor)``
with the 2-norm for vectors and the Frobenius norm for matrices (:func:`rel_err`).
The floor is the *scale of the terms that were summed* (e.g. total mass × length²
× velocity² for a Coriolis force), not a tiny number: float64 round-off is
relative to the size of the addends, so a result that cancels to near zero still
carries an absolute error of ``eps × scale``.

Mass scale. The random robots mix masses from 1e-3 to 1e3 kg. Norm-wise, the
light bodies' contributions fall below the round-off of the heavy ones, so the
relative error does not grow with the mass ratio (it would, entry-wise, in the
rows that only light bodies feed; that is why no test compares entry by entry).
"""

from __future__ import annotations

import numpy as np

EPS = float(np.finfo(np.float64).eps)  # 2.2e-16

# Sums of per-body terms (D, K, g, Ḋ, C, the skew residual): each body adds one
# term built with ~10 flops per entry (error ~10 eps of the term), and norm-wise
# the errors of the nb terms add, so the relative Frobenius/2-norm error grows
# linearly with the number of bodies; 64 eps per body leaves a 6x margin.
SUM_RTOL_PER_BODY = 64 * EPS

# Two different algorithms for the same τ (Euler-Lagrange sums over bodies,
# Newton-Euler recurses over the tree): the recursion carries each body's
# velocity and acceleration through up to nb joints and its wrench back through
# up to nb joints, so the error grows like nb² (depth × number of bodies),
# relative (2-norm) to the scale M (L|g| + L² (|q̈| + |q̇|²)).
ALGORITHM_RTOL_PER_BODY2 = 64 * EPS

# Positive definiteness: λ_min of the Jacobi-scaled S D S (S = diag(D)^-½, same
# definiteness as D) must exceed this times λ_max. By Cauchy-Schwarz on each
# body's PSD term the scaled entries carry an absolute error ≤ nb·10 eps whatever
# the masses, and eigvalsh adds nv eps ‖S D S‖ ≤ nv² eps: 64 nv² eps bounds both
# (≤ 3e-12 at nv = 14), far below the ~1e-9 of the worst drawn geometry.
PD_RTOL_PER_DOF2 = 64 * EPS

# Central differences with step h (in units of the velocity, |q̇| ≤ 2): the error
# is h² |f'''|/6 (≈ 1e-10 of the scale for h = 1e-5 and lengths ≤ a few m) plus
# eps |f| / h (≈ 2e-11 of the scale); 1e-7 relative (2-norm) leaves 1000x margin and
# does not depend on the number of bodies or the masses (f is linear in them).
FD_STEP = 1e-5
FD_RTOL = 1e-7

# Energy of a fine RK4 integration with τ = 0 and no gravity: truncation
# (ω_max dt)⁵ per step × 100 steps ≈ 1e-11 relative for rates ≤ 2 rad/s at
# dt = 1e-3; the round-off of K itself is nb × 64 eps. Allowed drift: 1e-8
# relative to K(0) over 0.1 s. Independent of the mass scale (K is linear in it).
ENERGY_DT = 1e-3
ENERGY_T = 0.1
ENERGY_DRIFT_RTOL = 1e-8

# Closed forms of the lecture's textbook arms: a handful of flops on O(1) numbers,
# two bodies: a few eps, 64 eps with margin (norm-wise, as everywhere).
CLOSED_FORM_RTOL = 64 * EPS

# Inertia tensors from a numerical integral: see tests/model/test_inertia.py, where each
# quadrature states its own error bound next to the quadrature.


def sum_rtol(n_bodies: int) -> float:
    """Tolerance for sums of per-body terms: ``n_bodies × SUM_RTOL_PER_BODY``."""
    return max(n_bodies, 1) * SUM_RTOL_PER_BODY


def algorithm_rtol(n_bodies: int) -> float:
    """Tolerance between two algorithms: ``n_bodies² × ALGORITHM_RTOL_PER_BODY2``."""
    return max(n_bodies, 1) ** 2 * ALGORITHM_RTOL_PER_BODY2


def pd_rtol(nv: int) -> float:
    """Smallest admissible λ_min/λ_max of the Jacobi-scaled mass matrix."""
    return max(nv, 1) ** 2 * PD_RTOL_PER_DOF2


def rel_err(a: object, b: object, floor: float = 0.0) -> float:
    """``‖a − b‖ / max(‖b‖, floor)``: 2-norm for vectors, Frobenius for matrices."""
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    den = max(float(np.linalg.norm(b)), floor, np.finfo(float).tiny)
    return float(np.linalg.norm(a - b)) / den
