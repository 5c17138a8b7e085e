"""Rotation matrices from rpy, quaternions and axis-angle, batched over leading axes.

Conventions: URDF rpy is fixed-axis X-Y-Z, ``R = Rz(yaw) Ry(pitch) Rx(roll)``.
Quaternions are ``(x, y, z, w)`` (Pinocchio's order, scalar last).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from mtr_dyn.errors import StateError
from mtr_dyn.model.state import real_array

Array = NDArray[np.float64]

# A proper rotation has RᵀR = I and det R = +1. Matrices computed in float64 meet
# both to ~1e-15, float32 or 7-digit text to ~1e-7; 1e-6 (as QUATERNION_NORM_TOL)
# accepts those and refuses anything built wrongly (a reflection, 2 I, 0).
ROTATION_TOL = 1e-6


def skew(v: Array) -> Array:
    """``[v]×`` such that ``[v]× w = v × w``; ``v`` of shape (..., 3) gives (..., 3, 3)."""
    v = np.asarray(v, dtype=float)
    out = np.zeros(v.shape[:-1] + (3, 3))
    out[..., 0, 1] = -v[..., 2]
    out[..., 0, 2] = v[..., 1]
    out[..., 1, 0] = v[..., 2]
    out[..., 1, 2] = -v[..., 0]
    out[..., 2, 0] = -v[..., 1]
    out[..., 2, 1] = v[..., 0]
    return out


def matrix_from_rpy(rpy: Array) -> Array:
    """URDF ``rpy`` (rad) to ``R = Rz(y) Ry(p) Rx(r)``; shape (..., 3) -> (..., 3, 3)."""
    rpy = np.asarray(rpy, dtype=float)
    cr, cp, cy = np.cos(rpy[..., 0]), np.cos(rpy[..., 1]), np.cos(rpy[..., 2])
    sr, sp, sy = np.sin(rpy[..., 0]), np.sin(rpy[..., 1]), np.sin(rpy[..., 2])
    R = np.empty(rpy.shape[:-1] + (3, 3))
    R[..., 0, 0] = cy * cp
    R[..., 0, 1] = cy * sp * sr - sy * cr
    R[..., 0, 2] = cy * sp * cr + sy * sr
    R[..., 1, 0] = sy * cp
    R[..., 1, 1] = sy * sp * sr + cy * cr
    R[..., 1, 2] = sy * sp * cr - cy * sr
    R[..., 2, 0] = -sp
    R[..., 2, 1] = cp * sr
    R[..., 2, 2] = cp * cr
    return R


def matrix_from_axis_angle(axis: Array, angle: Array) -> Array:
    """Rodrigues: ``R = I + sin θ [a]× + (1 − cos θ) [a]×²`` for a unit axis ``a``.

    ``axis`` (3,) or (..., 3), ``angle`` (...) in rad; returns (..., 3, 3).
    """
    axis = np.asarray(axis, dtype=float)
    angle = np.asarray(angle, dtype=float)
    K = skew(axis)
    K2 = K @ K
    s = np.sin(angle)[..., None, None]
    c = np.cos(angle)[..., None, None]
    return np.eye(3) + s * K + (1.0 - c) * K2


def matrix_from_quaternion(quat_xyzw: Array) -> Array:
    """Unit quaternion ``(x, y, z, w)`` to R; the caller normalises (see ``state.py``)."""
    qv = np.asarray(quat_xyzw, dtype=float)
    x, y, z, w = qv[..., 0], qv[..., 1], qv[..., 2], qv[..., 3]
    R = np.empty(qv.shape[:-1] + (3, 3))
    R[..., 0, 0] = 1 - 2 * (y * y + z * z)
    R[..., 0, 1] = 2 * (x * y - z * w)
    R[..., 0, 2] = 2 * (x * z + y * w)
    R[..., 1, 0] = 2 * (x * y + z * w)
    R[..., 1, 1] = 1 - 2 * (x * x + z * z)
    R[..., 1, 2] = 2 * (y * z - x * w)
    R[..., 2, 0] = 2 * (x * z - y * w)
    R[..., 2, 1] = 2 * (y * z + x * w)
    R[..., 2, 2] = 1 - 2 * (x * x + y * y)
    return R


def quaternion_multiply(a: Array, b: Array) -> Array:
    """Hamilton product ``a ⊗ b`` of quaternions ``(x, y, z, w)``, (..., 4).

    ``R(a ⊗ b) = R(a) R(b)``."""
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    av, aw = a[..., :3], a[..., 3:4]
    bv, bw = b[..., :3], b[..., 3:4]
    vec = aw * bv + bw * av + cross(av, bv)
    w = aw * bw - np.sum(av * bv, axis=-1, keepdims=True)
    return np.concatenate([vec, w], axis=-1)


def quaternion_exp(w: Array) -> Array:
    """Unit quaternion ``(x, y, z, w)`` of the rotation vector ``w`` (rad), (..., 3) -> (..., 4):
    ``(sin(θ/2) w/θ, cos(θ/2))`` with θ = |w|, by its series below θ = 1e-4."""
    w = np.asarray(w, dtype=float)
    theta = np.linalg.norm(w, axis=-1, keepdims=True)
    small = theta < 1e-4
    # sin(θ/2)/θ = 1/2 − θ²/48 + O(θ⁴): the error at 1e-4 is below 1e-18.
    safe = np.where(small, 1.0, theta)
    factor = np.where(small, 0.5 - theta**2 / 48.0, np.sin(theta / 2.0) / safe)
    return np.concatenate([factor * w, np.cos(theta / 2.0)], axis=-1)


def quaternion_from_matrix(R: Array) -> Array:
    """Rotation matrix (3, 3) to a unit quaternion ``(x, y, z, w)`` with ``w >= 0``."""
    R = np.asarray(R, dtype=float)
    tr = np.trace(R)
    if tr > 0:
        s = 2.0 * np.sqrt(tr + 1.0)
        q = np.array(
            [(R[2, 1] - R[1, 2]) / s, (R[0, 2] - R[2, 0]) / s, (R[1, 0] - R[0, 1]) / s, s / 4]
        )
    else:
        i = int(np.argmax(np.diag(R)))
        j, k = (i + 1) % 3, (i + 2) % 3
        s = 2.0 * np.sqrt(1.0 + R[i, i] - R[j, j] - R[k, k])
        q = np.empty(4)
        q[i] = s / 4
        q[j] = (R[j, i] + R[i, j]) / s
        q[k] = (R[k, i] + R[i, k]) / s
        q[3] = (R[k, j] - R[j, k]) / s
    q /= np.linalg.norm(q)
    return q if q[3] >= 0 else -q


def rotation_error(R: Array) -> tuple[Array, Array]:
    """``max |RᵀR − I|`` and ``det R`` of (..., 3, 3): 0 and 1 for a rotation."""
    RtR = np.swapaxes(R, -1, -2) @ R
    return np.max(np.abs(RtR - np.eye(3)), axis=(-2, -1)), np.linalg.det(R)


def as_rotation(R: object, name: str = "R") -> Array:
    """``R`` (..., 3, 3) checked to be proper rotations within ``ROTATION_TOL``.

    Raises:
        StateError: not a finite real (..., 3, 3) array, not orthonormal
            (``max |RᵀR − I| > ROTATION_TOL``), or a reflection (det R < 0).
    """
    A = real_array(R, name)
    if A.ndim < 2 or A.shape[-2:] != (3, 3):
        raise StateError(f"{name} has shape {A.shape}; expected (..., 3, 3)")
    err, det = rotation_error(A)
    bad = (err > ROTATION_TOL) | (np.abs(det - 1.0) > ROTATION_TOL)
    if np.any(bad):
        i = tuple(int(k) for k in np.argwhere(np.atleast_1d(bad))[0]) if A.ndim > 2 else ()
        at = f" (at batch index {i})" if i else ""
        e, d = float(np.atleast_1d(err)[i or 0]), float(np.atleast_1d(det)[i or 0])
        raise StateError(
            f"{name} is not a rotation{at}: max |RᵀR − I| = {e:.3g} and det R = {d:.6g}; "
            f"expected an orthonormal matrix with det +1 within {ROTATION_TOL:g}"
        )
    return A


def rotation_vector_from_matrix(R: Array) -> Array:
    """Axis-angle ``θ a`` of R (the log map), robust near 0 and π; (..., 3, 3) -> (..., 3).

    Raises:
        StateError: R is not a proper rotation (see :func:`as_rotation`): the log
            map of a reflection, of 2 I or of 0 does not exist.
    """
    return log_map(as_rotation(R))


def log_map(R: Array) -> Array:
    """:func:`rotation_vector_from_matrix` without the check, for callers whose R is a
    rotation by construction (products of rotations computed here)."""
    cos_t = np.clip((np.trace(R, axis1=-2, axis2=-1) - 1.0) / 2.0, -1.0, 1.0)
    theta = np.arccos(cos_t)
    w = np.stack(
        [R[..., 2, 1] - R[..., 1, 2], R[..., 0, 2] - R[..., 2, 0], R[..., 1, 0] - R[..., 0, 1]],
        axis=-1,
    )
    s = np.sin(theta)
    # θ/(2 sin θ) → 1/2 as θ → 0 (series), so small angles keep full precision.
    small = theta < 1e-6
    factor = np.where(small, 0.5 + theta**2 / 12.0, theta / (2.0 * np.where(small, 1.0, s)))
    out = factor[..., None] * w
    # Near π the antisymmetric part vanishes: take the axis from the symmetric part.
    near_pi = theta > np.pi - 1e-4
    if np.any(near_pi):
        Rn = R[near_pi] if R.ndim > 2 else R[None]
        th = theta[near_pi] if R.ndim > 2 else np.atleast_1d(theta)
        B = (Rn + np.eye(3)) / 2.0
        idx = np.argmax(np.diagonal(B, axis1=-2, axis2=-1), axis=-1)
        axes = B[np.arange(len(idx)), :, idx]
        axes /= np.linalg.norm(axes, axis=-1, keepdims=True)
        # Fix the sign with the (small) antisymmetric part where it is informative.
        wn = w[near_pi] if R.ndim > 2 else w[None]
        sign = np.where(np.einsum("...i,...i->...", axes, wn) < 0, -1.0, 1.0)
        vals = axes * (sign * th)[..., None]
        if R.ndim > 2:
            out[near_pi] = vals
        else:
            out = vals[0]
    return out


def cross(a: Array, b: Array) -> Array:
    """``a × b`` over the last axis (3), broadcasting the leading axes.

    Written out component by component: ``np.cross`` costs ~15 µs of set-up per
    call, which dominates the per-body loops of this package at small batches.
    """
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    a0, a1, a2 = a[..., 0], a[..., 1], a[..., 2]
    b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
    out = np.empty(np.broadcast_shapes(a.shape, b.shape))
    out[..., 0] = a1 * b2 - a2 * b1
    out[..., 1] = a2 * b0 - a0 * b2
    out[..., 2] = a0 * b1 - a1 * b0
    return out
