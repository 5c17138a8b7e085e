"""Continuous joints, θ <-> (cos θ, sin θ), and the free-flyer quaternion,
(x, y, z, w) <-> (w, x, y, z) <-> rotation matrix. See :mod:`mtr_dyn.engines.conventions`.
"""

from __future__ import annotations

import numpy as np


def cos_sin_from_angle(theta: float) -> np.ndarray:
    """Pinocchio's unbounded revolute joint stores the unit complex number ``e^{iθ}``."""
    return np.array([np.cos(theta), np.sin(theta)])


def angle_from_cos_sin(cos_sin: np.ndarray) -> float:
    """Inverse of :func:`cos_sin_from_angle`: ``θ = atan2(sin, cos)`` in (-π, π]."""
    return float(np.arctan2(cos_sin[1], cos_sin[0]))


def quat_wxyz_from_xyzw(quat_xyzw: np.ndarray) -> np.ndarray:
    """Ours and Pinocchio store ``(qx, qy, qz, qw)``; MuJoCo stores ``(qw, qx, qy, qz)``."""
    x, y, z, w = np.asarray(quat_xyzw, dtype=float)
    return np.array([w, x, y, z])


def quat_xyzw_from_wxyz(quat_wxyz: np.ndarray) -> np.ndarray:
    """Inverse of :func:`quat_wxyz_from_xyzw`."""
    w, x, y, z = np.asarray(quat_wxyz, dtype=float)
    return np.array([x, y, z, w])


def matrix_from_quat_xyzw(quat_xyzw: np.ndarray) -> np.ndarray:
    """``R_world_base`` from a unit quaternion ``(qx, qy, qz, qw)`` (Hamilton convention)."""
    x, y, z, w = np.asarray(quat_xyzw, dtype=float) / np.linalg.norm(quat_xyzw)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


def quat_xyzw_from_matrix(R: np.ndarray) -> np.ndarray:
    """Unit quaternion ``(qx, qy, qz, qw)`` with ``qw >= 0`` of a rotation matrix."""
    R = np.asarray(R, dtype=float)
    # Shepperd's method: pick the largest of (trace, R00, R11, R22) for stability.
    tr = np.trace(R)
    k = int(np.argmax([tr, R[0, 0], R[1, 1], R[2, 2]]))
    if k == 0:
        s = 2.0 * np.sqrt(1.0 + tr)
        q = [(R[2, 1] - R[1, 2]) / s, (R[0, 2] - R[2, 0]) / s, (R[1, 0] - R[0, 1]) / s, s / 4]
    elif k == 1:
        s = 2.0 * np.sqrt(1.0 + R[0, 0] - R[1, 1] - R[2, 2])
        q = [s / 4, (R[0, 1] + R[1, 0]) / s, (R[0, 2] + R[2, 0]) / s, (R[2, 1] - R[1, 2]) / s]
    elif k == 2:
        s = 2.0 * np.sqrt(1.0 + R[1, 1] - R[0, 0] - R[2, 2])
        q = [(R[0, 1] + R[1, 0]) / s, s / 4, (R[1, 2] + R[2, 1]) / s, (R[0, 2] - R[2, 0]) / s]
    else:
        s = 2.0 * np.sqrt(1.0 + R[2, 2] - R[0, 0] - R[1, 1])
        q = [(R[0, 2] + R[2, 0]) / s, (R[1, 2] + R[2, 1]) / s, s / 4, (R[1, 0] - R[0, 1]) / s]
    q = np.array(q)
    return q if q[3] >= 0 else -q


__all__ = [
    "cos_sin_from_angle",
    "angle_from_cos_sin",
    "quat_wxyz_from_xyzw",
    "quat_xyzw_from_wxyz",
    "matrix_from_quat_xyzw",
    "quat_xyzw_from_matrix",
]
