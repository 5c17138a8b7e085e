"""Singularity measures of Jacobians (lecture REMINDERs 2, 3, 6), batched (..., m, n).

Manipulability (Yoshikawa 1985): ``μ = Π_i σ_i = √det(J Jᵀ)``. The notes' ``|det J|``
holds for a square J only (ERRATA 4). For a 6-row J of an arm with n < 6 joints,
``J Jᵀ`` is singular and ``√det(J Jᵀ) = 0`` at every configuration; the kind
``'nonzero'`` returns instead the product of the n singular values (``√det(JᵀJ)``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from mtr_dyn.errors import StateError
from mtr_dyn.kinematics.pseudoinverse import DEFAULT_RTOL, as_matrices, relative_tolerance
from mtr_dyn.model.state import finite_result, real_array, real_scalar

Array = NDArray[np.float64]

# |sin θ5| below this counts as the wrist singularity θ5 = 0 or π: joint angles
# carry ~1e-15 rad of round-off, and 1e-9 keeps a wide margin above it.
WRIST_SINGULAR_TOL = 1e-9


def manipulability(
    J: object, kind: Literal["yoshikawa", "det", "nonzero"] = "yoshikawa"
) -> Array:
    """Manipulability of J (..., m, n); returns (...).

    Kinds:
        ``'yoshikawa'``: ``√det(J Jᵀ)`` = product of the m singular values; 0 when
            m > n (J Jᵀ is m×m of rank <= n).
        ``'det'``: ``|det J|``, square J only (equal to ``'yoshikawa'`` there).
        ``'nonzero'``: product of the min(m, n) singular values, i.e. ``√det(JᵀJ)``
            when m > n: useful for a 6-row J of an arm with fewer than 6 joints.
    """
    A = as_matrices(J)
    m, n = A.shape[-2:]
    if kind == "det":
        if m != n:
            raise StateError(f"kind='det' needs a square J, got {m}x{n}; use 'yoshikawa'")
        return finite_result(np.abs(np.linalg.det(A)), "manipulability", None, J=A)
    if kind not in ("yoshikawa", "nonzero"):
        raise StateError(f"kind={kind!r}; expected 'yoshikawa', 'det' or 'nonzero'")
    if kind == "yoshikawa" and m > n:
        return np.zeros(A.shape[:-2])
    s = np.linalg.svd(A, compute_uv=False)
    return finite_result(np.prod(s, axis=-1), "manipulability", None, J=A)


def condition_number(J: object) -> Array:
    """``σ_max / σ_min`` over the min(m, n) singular values; ``inf`` when σ_min = 0.

    The one function whose result may be infinite: ``inf`` is the condition number
    of a singular J (as ``numpy.linalg.cond`` gives it), not an overflow.
    """
    s = np.linalg.svd(as_matrices(J), compute_uv=False)
    with np.errstate(divide="ignore"):
        return np.where(s[..., -1] > 0, s[..., 0] / np.where(s[..., -1] > 0, s[..., -1], 1), np.inf)


@dataclass(frozen=True)
class SingularDirections:
    """SVD of J with the directions lost at (or near) a singularity.

    Attributes:
        sigma: (..., min(m, n)) singular values, decreasing.
        U: (..., m, m) left singular vectors (task space, columns).
        V: (..., n, n) right singular vectors (joint space, columns).
        lost_task: (..., m) bool, columns of U along which no joint motion produces a
            task velocity (σ <= rtol σ_max, or beyond the n columns when m > n).
        null_joint: (..., n) bool, columns of V that are null motions (J v = 0), the
            ones with σ <= rtol σ_max and those beyond m when n > m.
    """

    sigma: Array
    U: Array
    V: Array
    lost_task: Array
    null_joint: Array

    def task_directions(self) -> Array:
        """(m, k) lost task-space directions of an unbatched J."""
        if self.U.ndim != 2:
            raise StateError("task_directions() is for an unbatched J; index the masks")
        return self.U[:, self.lost_task]

    def null_motions(self) -> Array:
        """(n, k) joint-space null motions of an unbatched J."""
        if self.V.ndim != 2:
            raise StateError("null_motions() is for an unbatched J; index the masks")
        return self.V[:, self.null_joint]


def singular_directions(J: object, rtol: float = DEFAULT_RTOL) -> SingularDirections:
    """Task directions lost and joint null motions of J (..., m, n), cut-off ``rtol σ_max``."""
    A = as_matrices(J)
    r = relative_tolerance(rtol)
    m, n = A.shape[-2:]
    U, s, Vt = np.linalg.svd(A, full_matrices=True)
    k = min(m, n)
    small = s <= r * s[..., :1]
    lost = np.ones(A.shape[:-2] + (m,), dtype=bool)
    lost[..., :k] = small
    null = np.ones(A.shape[:-2] + (n,), dtype=bool)
    null[..., :k] = small
    return SingularDirections(s, U, np.swapaxes(Vt, -1, -2), lost, null)


def elbow_determinant(a2: object, a3: object, q: object) -> Array:
    """``det J11`` of the anthropomorphic arm (Spong's DH frames), q (..., >= 3).

    ``det J11 = −a2 a3 s3 (a2 c2 + a3 c23)`` for the J11 printed in the lecture's
    REMINDER 3 (linear Jacobian of o3). The notes print the same product without the
    minus sign: the zero set (``s3 = 0``: elbow; ``a2 c2 + a3 c23 = 0``: wrist centre
    on z0) is the same, the sign is not.
    """
    qa = real_array(q, "q")
    if qa.ndim < 1 or qa.shape[-1] < 3:
        raise StateError(f"q has shape {qa.shape}; expected (..., n) with n >= 3")
    q2, q3 = qa[..., 1], qa[..., 2]
    a2_, a3_ = real_array(a2, "a2"), real_array(a3, "a3")
    out = -a2_ * a3_ * np.sin(q3) * (a2_ * np.cos(q2) + a3_ * np.cos(q2 + q3))
    return finite_result(out, "elbow_determinant", None, a2=a2_, a3=a3_)


def wrist_singular(q5: object, atol: float = WRIST_SINGULAR_TOL) -> Array:
    """True where the spherical wrist is singular: θ5 = 0 or π (``|sin θ5| <= atol``)."""
    tol = real_scalar(atol, "atol")
    if tol < 0:
        raise StateError(f"atol must be >= 0, got {tol!r}")
    return np.abs(np.sin(real_array(q5, "q5"))) <= tol
