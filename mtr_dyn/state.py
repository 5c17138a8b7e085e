"""Validation of numeric inputs: shapes, finiteness, the base quaternion rule.

Batching rule of the whole package: a state of shape (n,) gives unbatched
results; a batch of shape (B, n) gives results with a leading B axis.

Quaternion rule: the floating base's quaternion ``(x, y, z, w)`` must have unit
norm to within ``QUATERNION_NORM_TOL``; it is then renormalised exactly. A
quaternion further from unit norm is rejected, because a silently normalised
garbage quaternion hides a bug in the caller (Pinocchio's bias is corrupted by a
non-unit quaternion while its mass matrix is not, see conventions).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from .errors import StateError
from .model import Robot

Array = NDArray[np.float64]

# Unit-norm tolerance: float32 round-trips and 7-digit text give ~1e-7; a larger
# deviation means the caller built the quaternion wrongly.
QUATERNION_NORM_TOL = 1e-6


def as_batch(robot: Robot, x: object, size: int, what: str) -> tuple[Array, bool]:
    """``x`` as a (B, size) float array, and whether the input was a single state."""
    try:
        arr = np.asarray(x, dtype=float)
    except (TypeError, ValueError):
        raise StateError(f"{what} of robot {robot.name!r} is not numeric") from None
    if arr.ndim not in (1, 2) or arr.shape[-1] != size:
        raise StateError(
            f"{what} of robot {robot.name!r} has shape {arr.shape}; "
            f"expected ({size},) or (B, {size})"
        )
    if not np.all(np.isfinite(arr)):
        flat = arr.reshape(-1, size)
        bad = np.argwhere(~np.isfinite(flat))[0]
        raise StateError(
            f"{what} of robot {robot.name!r} has a non-finite entry {flat[tuple(bad)]!r} "
            f"at index {tuple(int(i) for i in bad)}"
        )
    single = arr.ndim == 1
    return arr.reshape(-1, size), single


def configuration(robot: Robot, q: object) -> tuple[Array, bool]:
    """Validated q as (B, nq) with the base quaternion normalised; see the module rule."""
    qb, single = as_batch(robot, q, robot.nq, "q")
    if robot.floating_base:
        quat = qb[:, 3:7]
        norm = np.linalg.norm(quat, axis=1)
        bad = np.abs(norm - 1.0) > QUATERNION_NORM_TOL
        if np.any(bad):
            i = int(np.argmax(bad))
            raise StateError(
                f"q of robot {robot.name!r}: base quaternion (x, y, z, w) = {quat[i].tolist()} "
                f"has norm {norm[i]:.9g}; expected 1 within {QUATERNION_NORM_TOL:g}"
            )
        qb = qb.copy()
        qb[:, 3:7] = quat / norm[:, None]
    return qb, single


def matching(robot: Robot, x: object, batch: int, what: str) -> Array:
    """A velocity-sized input (v, a, tau) broadcast to ``batch`` rows."""
    arr, single = as_batch(robot, x, robot.nv, what)
    if arr.shape[0] == batch:
        return arr
    if single or arr.shape[0] == 1:
        return np.broadcast_to(arr, (batch, robot.nv))
    raise StateError(f"{what} has {arr.shape[0]} rows but q has {batch}")


def unbatch(x: Array, single: bool) -> Array:
    """Drop the batch axis again for single-state calls."""
    return x[0] if single else x
