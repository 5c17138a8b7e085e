"""Validation of numeric inputs and outputs: the one gate every public function uses.

Input rule: every numeric argument (q, v, a, tau, a point, a wrench, a matrix, a
tolerance) goes through :func:`real_array`: real numbers only (float or integer
dtypes; complex, text, bool and Python objects are refused, never cast, so an
imaginary part cannot be dropped silently), finite, float64 out. The error names
the argument, its robot, and the first bad entry as ``q[3]`` (single state) or
``q[1, 3]`` (row, column of a batch).

Batching rule of the whole package: a state of shape (n,) gives unbatched
results; a batch of shape (B, n) gives results with a leading B axis (B = 0
included: empty results of the right shape).

Quaternion rule: the floating base's quaternion ``(x, y, z, w)`` and the
quaternion of every ball joint must have unit norm to within
``QUATERNION_NORM_TOL``; each is then renormalised exactly. A
quaternion further from unit norm is rejected, because a silently normalised
garbage quaternion hides a bug in the caller (Pinocchio's bias is corrupted by a
non-unit quaternion while its mass matrix is not, see conventions).

Size rule: a call whose result would pass :data:`MAX_RESULT_BYTES` is refused at once,
naming the size (:func:`check_result_bytes`), before anything is allocated: the
tensors with nv³ or nv⁴ entries per state grow past a machine's memory long before a
batch of D does.

Output rule: a result is never non-finite. Finite inputs can still overflow
float64 (a prismatic q of 1e300 m squared in D, a rate of 1e200 squared in the
bias); :func:`finite_result` then raises StateError naming the inputs and their
largest entries instead of returning inf or nan.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from mtr_dyn.errors import StateError
from mtr_dyn.model.robot import Robot

Array = NDArray[np.float64]

# Unit-norm tolerance: float32 round-trips and 7-digit text give ~1e-7; a larger
# deviation means the caller built the quaternion wrongly.
QUATERNION_NORM_TOL = 1e-6

# Largest result one call may return (bytes): 2 GiB, a tenth of a workstation's
# memory, leaving room for the work arrays of the call (a few more of its size).
MAX_RESULT_BYTES = 2 * 1024**3

# dtype kinds that are real numbers: float, signed and unsigned integer.
_REAL_KINDS = ("f", "i", "u")
_FLOAT64 = np.dtype(np.float64)
_KIND_NAMES = {"c": "complex", "b": "bool", "U": "text", "S": "bytes", "O": "Python objects"}


def _where(name: str, robot: Robot | str | None) -> str:
    owner = robot.name if isinstance(robot, Robot) else robot
    return f"{name} of robot {owner!r}" if owner is not None else name


def _index(name: str, idx: tuple[int, ...]) -> str:
    return f"{name}[{', '.join(str(i) for i in idx)}]"


# Ones vectors by length for :func:`_all_finite` (read-only, shared; small sizes only).
_ONES: dict[int, Array] = {}
_ONES_CACHED_UP_TO = 512  # all cached vectors together: at most 1 MB


def _ones(n: int) -> Array:
    v = _ONES.get(n)
    if v is None:
        v = np.ones(n)
        if n <= _ONES_CACHED_UP_TO:
            v.setflags(write=False)
            _ONES[n] = v
    return v


def _all_finite(arr: Array) -> bool:
    """True when every entry is finite.

    ``Σ x_i`` as one BLAS dot with a ones vector is non-finite whenever an entry is
    (inf and nan propagate through additions), at ~0.7 µs for 81 entries, a third
    of ``isfinite().all()``. Only if the sum is not finite (an entry is, or the
    sum of entries near 1.8e308 overflowed) is the exact test run. Past the cached
    sizes (a batch of results) the sum is a plain reduction: a fresh ones vector of
    14 million entries (talos' D at B = 10,000) cost 10 µs per state.
    """
    flat = arr if arr.ndim == 1 else arr.reshape(-1)
    if flat.size <= _ONES_CACHED_UP_TO:
        total = np.dot(flat, _ones(flat.size))
    else:
        with np.errstate(over="ignore", invalid="ignore"):
            total = np.add.reduce(flat)
    if math.isfinite(total):
        return True
    return bool(np.isfinite(arr).all())


def real_array(x: object, name: str, robot: Robot | str | None = None) -> Array:
    """``x`` as a finite float64 array of any shape; StateError otherwise.

    Args:
        x: the argument as given (array, list, scalar).
        name: its name in the caller's signature (``q``, ``J``, ``point``).
        robot: the robot (or its name) it belongs to, for the message.
    """
    if type(x) is np.ndarray and x.dtype is _FLOAT64:  # the common case, checked first
        if not _all_finite(x):
            _raise_non_finite(x, name, robot)
        return x
    try:
        arr = x if isinstance(x, np.ndarray) else np.asarray(x)
    except (TypeError, ValueError) as exc:  # ragged nested lists
        raise StateError(f"{_where(name, robot)} is not numeric: {exc}") from None
    kind = arr.dtype.kind
    if kind not in _REAL_KINDS:
        what = _KIND_NAMES.get(kind, f"dtype {arr.dtype}")
        raise StateError(
            f"{_where(name, robot)} is not real numeric: it holds {what} "
            f"(dtype {arr.dtype}); expected float or integer numbers"
        )
    if arr.dtype != np.float64:
        arr = arr.astype(np.float64)  # float32, longdouble (may overflow: checked below), ints
    if not _all_finite(arr):
        _raise_non_finite(arr, name, robot)
    return arr


def _raise_non_finite(arr: Array, name: str, robot: Robot | str | None) -> None:
    bad = tuple(int(i) for i in np.argwhere(~np.isfinite(arr))[0])
    at = f" at {_index(name, bad)}" if bad else ""
    raise StateError(f"{_where(name, robot)} has a non-finite entry {float(arr[bad])!r}{at}")


def real_scalar(x: object, name: str) -> float:
    """A finite real number (a tolerance, a damping, a step); StateError otherwise."""
    arr = real_array(x, name)
    if arr.ndim != 0:
        raise StateError(f"{name} must be one number, got shape {arr.shape}")
    return float(arr)


def as_batch(robot: Robot, x: object, size: int, what: str) -> tuple[Array, bool]:
    """``x`` as a (B, size) float array, and whether the input was a single state."""
    arr = real_array(x, what, robot)
    if arr.ndim not in (1, 2) or arr.shape[-1] != size:
        raise StateError(
            f"{what} of robot {robot.name!r} has shape {arr.shape}; "
            f"expected ({size},) or (B, {size})"
        )
    single = arr.ndim == 1
    return arr.reshape(-1, size), single


def quaternion_blocks(robot: Robot) -> tuple[tuple[int, str], ...]:
    """``(first q index, what)`` of every quaternion in q: the base's, then each ball's."""
    blocks = [(3, "base quaternion")] if robot.floating_base else []
    if robot.has_ball:
        blocks += [
            (robot.q_index(j), f"quaternion of ball joint {joint.name!r}")
            for j, joint in enumerate(robot.joints)
            if joint.is_ball
        ]
    return tuple(blocks)


def configuration(robot: Robot, q: object, name: str = "q") -> tuple[Array, bool]:
    """Validated q as (B, nq) with every quaternion normalised; see the module rule.

    ``name``: the argument's name in the caller's signature, for the messages.
    """
    qb, single = as_batch(robot, q, robot.nq, name)
    blocks = quaternion_blocks(robot) if robot.floating_base or robot.has_ball else ()
    if blocks:
        qb = qb.copy()
    for start, what in blocks:
        quat = qb[:, start : start + 4]
        norm = np.linalg.norm(quat, axis=1)
        bad = np.abs(norm - 1.0) > QUATERNION_NORM_TOL
        if np.any(bad):
            i = int(np.argmax(bad))
            row = "" if single else f" (row {i})"
            raise StateError(
                f"{name} of robot {robot.name!r}: {what} (x, y, z, w) = {quat[i].tolist()}"
                f"{row} (q[{start}:{start + 4}]) has norm {norm[i]:.9g}; expected 1 within "
                f"{QUATERNION_NORM_TOL:g}"
            )
        qb[:, start : start + 4] = quat / norm[:, None]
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


def result(out: Array, single: bool, function: str, robot: Robot, **inputs: Array) -> Array:
    """:func:`finite_result` of a batched ``out``, then :func:`unbatch`: the exit of
    every batched public function (inputs as the (B, n) batches it computed with)."""
    if not _all_finite(out):
        finite_result(out, function, robot, single, **inputs)
    return out[0] if single else out


def _non_finite_model(robot: Robot) -> str:
    """What of the model is not finite ('' if all is): a Robot built by hand (or by
    ``replace``) is not validated the way a URDF is."""
    if not np.all(np.isfinite(robot.gravity)):
        return f"the model's gravity {robot.gravity.tolist()} is not finite"
    if not np.all(np.isfinite(robot.armature)):
        return f"the model's armature {robot.armature.tolist()} is not finite"
    for body in robot.bodies:
        if not (math.isfinite(body.mass) and _all_finite(body.com) and _all_finite(body.inertia)):
            return f"body {body.name!r} has a non-finite mass, com or inertia"
    for joint in robot.joints:
        if not (_all_finite(joint.placement) and _all_finite(joint.axis)):
            return f"joint {joint.name!r} has a non-finite origin or axis"
    return ""


def _model_extremes(robot: Robot) -> str:
    """The model's largest length and mass, with where they are: when the inputs
    are moderate, these are the numbers that overflowed."""
    origin = max(robot.joints, key=lambda j: float(np.max(np.abs(j.placement[:3, 3]))))
    heavy = max(robot.bodies, key=lambda b: max(b.mass, float(np.max(np.abs(b.inertia)))))
    return (
        f"model: largest joint origin {float(np.max(np.abs(origin.placement[:3, 3]))):.3g} m "
        f"(joint {origin.name!r}), largest mass or inertia "
        f"{max(heavy.mass, float(np.max(np.abs(heavy.inertia)))):.3g} (body {heavy.name!r})"
    )


def finite_result(
    out: Array, function: str, robot: Robot | str | None, _single: bool = False, **inputs: Array
) -> Array:
    """``out`` unchanged if every entry is finite; else StateError naming the inputs.

    The message gives, for each input, its largest magnitude and where it is, so
    the caller sees which one overflowed float64 (or that none is large, and the
    model's own numbers are to blame). ``_single``: the inputs are (1, n) batches
    of a single state, whose row index is not shown.
    """
    if _all_finite(out):
        return out
    if isinstance(robot, Robot):
        broken = _non_finite_model(robot)
        if broken:
            raise StateError(f"{_where(function, robot)} is not finite: {broken}")
    parts = []
    for name, arr in inputs.items():
        a = np.abs(np.asarray(arr, dtype=float))
        if a.size:
            idx = tuple(int(i) for i in np.unravel_index(int(np.argmax(a)), a.shape))
            shown = idx[1:] if _single and a.ndim == 2 else idx
            parts.append(f"max |{name}| = {float(a[idx]):.3g} at {_index(name, shown)}")
    if isinstance(robot, Robot):
        parts.append(_model_extremes(robot))
    given = "; ".join(parts) if parts else "no numeric input"
    raise StateError(
        f"{_where(function, robot)} overflowed float64 (the result would be inf or nan): "
        f"{given}. Inputs (or model numbers) this large cannot be evaluated in double "
        "precision; scale them down"
    )


def check_result_bytes(
    robot: Robot, B: int, power: int, function: str, limit: int = MAX_RESULT_BYTES
) -> None:
    """Refuse a float64 result of ``B × nv**power`` entries above ``limit`` bytes.

    Raises:
        StateError: naming the function, the robot, B, nv and the size in bytes.
    """
    size = 8 * B * robot.nv**power
    if size > limit:
        sup = {3: "³", 4: "⁴"}.get(power, f"^{power}")
        raise StateError(
            f"{function} of robot {robot.name!r}: {B} state(s) × nv{sup} = {B} × "
            f"{robot.nv}{sup} float64 is {size:,} bytes ({size / 1024**3:.2f} GiB), above "
            f"the limit of {limit:,} bytes (MAX_RESULT_BYTES); pass fewer states per call"
        )
