"""Live: the single-state (B = 1) path: the common call checked cheaply, one compiled entry.

At B = 1 the batch machinery costs more than the arithmetic: on panda the Python
gate (:func:`mtr_dyn.model.state.configuration`, the exit check
:func:`mtr_dyn.model.state.result`), the dispatch rule's environment read, the packing and
numba's typing of ~16 arguments took ~10 of the 12 µs of ``mass_matrix``. Each
function here is tried first by its public function and answers only the common
case: numba available and not switched off, a robot without ball joints, and
inputs that are C-contiguous, writeable float64 vectors of the right length (a
1-D ``numpy.ndarray`` of exactly that dtype object, so a byte-swapped or
subclassed array is not common). Then one compiled entry of
:mod:`mtr_dyn.compiled.kernels.single` (or :mod:`mtr_dyn.compiled.kernels.coriolis`)
checks finiteness
and the quaternion norms, computes, and checks that the result is finite.

Every other case, and every failed check, returns None: the caller then runs its
full path, whose gate raises the documented error (the same message as before,
since the same code raises it) or computes the case (lists, integers, float32,
batches, ball joints, ``MTR_DYN_NO_NUMBA=1``). Nothing is planned per call: the
model's buffers are the robot's one packing (``fb``, ``ib`` of
:class:`mtr_dyn.compiled.packing.Packed`) and the checks' shapes its ``single`` part, both
built once per Robot in its layout. Results equal the batch path: D to the bit (the one
composite-bodies loop of :mod:`mtr_dyn.compiled.kernels.composite`;
tests/compiled/test_single_state_bits.py),
the Jacobian and C(q, q̇) to round-off (their own loops; tests/compiled/test_single_state.py).
The bias, τ and q̈ keep their batch path at B = 1 (their kernels are being
rewritten); an entry for them would follow D's.
"""

from __future__ import annotations

from types import ModuleType

import numpy as np
from numpy.typing import NDArray

from mtr_dyn.compiled.numba_switch import numba_switched_off
from mtr_dyn.compiled.packing import LAYOUTS, SingleState, layout
from mtr_dyn.model.robot import Robot

Array = NDArray[np.float64]

_F64 = np.dtype(np.float64)
_POINT = (3,)
_ORIGIN = np.zeros(3)  # read by the Jacobian entry, never written

_MODULES: list[ModuleType] = []


def _kernels() -> ModuleType:
    """:mod:`mtr_dyn.compiled.kernels.single`, imported on first use (numba imports:
    only called for a usable :class:`SingleState`)."""
    if not _MODULES:
        from mtr_dyn.compiled.kernels import single as _numba_single

        _MODULES.append(_numba_single)
    return _MODULES[0]


def _plain(x: object, shape: tuple[int, ...]) -> bool:
    """``x`` is a C-contiguous, writeable float64 ndarray of ``shape`` (the compiled
    entries' one specialisation; anything else goes the full path)."""
    if type(x) is not np.ndarray or x.dtype is not _F64 or x.shape != shape:
        return False
    flags = x.flags
    return flags.c_contiguous and flags.writeable


def _ready(robot: Robot) -> SingleState | None:
    lay = LAYOUTS.get(id(robot))  # layout()'s cache hit, inlined: this runs at every call
    if lay is None or lay.robot_ref() is not robot:
        lay = layout(robot)
    e = lay.single
    return e if e.usable and not numba_switched_off() else None


def mass_matrix(robot: Robot, q: object) -> Array | None:
    """``D(q)`` (nv, nv) for one plain state, or None (the caller's full path decides).

    :func:`_ready` and :func:`_plain` written out: two Python calls are ~0.15 µs, a
    tenth of panda's D at B = 1.
    """
    lay = LAYOUTS.get(id(robot))
    if lay is None or lay.robot_ref() is not robot:
        lay = layout(robot)
    e = lay.single
    if not e.usable or numba_switched_off():
        return None
    if type(q) is not np.ndarray or q.dtype is not _F64 or q.shape != e.q_shape:
        return None
    flags = q.flags
    if not (flags.c_contiguous and flags.writeable):
        return None
    out = np.zeros(e.D_shape)
    k = _MODULES[0] if _MODULES else _kernels()
    return out if k.mass_matrix_one(q, e.fb, e.ib, out) == 0 else None


def geometric_jacobian(
    robot: Robot, q: object, link: object, point: object | None
) -> Array | None:
    """The (6, nv) Jacobian of :func:`mtr_dyn.kinematics.jacobian.geometric_jacobian` for one plain
    state (and a plain 3-vector ``point`` if given), or None (checks written out as in
    :func:`mass_matrix`)."""
    lay = LAYOUTS.get(id(robot))
    if lay is None or lay.robot_ref() is not robot:
        lay = layout(robot)
    e = lay.single
    if not e.usable or numba_switched_off() or type(link) is not str:
        return None
    if type(q) is not np.ndarray or q.dtype is not _F64 or q.shape != e.q_shape:
        return None
    flags = q.flags
    if not (flags.c_contiguous and flags.writeable):
        return None
    fr = e.frames.get(link)
    if fr is None:
        try:
            frame = robot.frame(link)
        except KeyError:
            return None  # the full path raises the UnknownNameError
        # (4, 3): the frame's rotation (rows 0-2) and origin (row 3) in the body frame.
        placed = np.concatenate([frame.placement[:3, :3], frame.placement[None, :3, 3]])
        fr = (frame.body, np.ascontiguousarray(placed, dtype=np.float64))
        e.frames[link] = fr
    if point is None:
        point = _ORIGIN  # the link origin: frame_p + R 0, exactly frame_p
    elif not _plain(point, _POINT):
        return None
    out = np.zeros(e.J_shape)
    k = _MODULES[0] if _MODULES else _kernels()
    status = k.jacobian_one(q, fr[0], fr[1], point, e.fb, e.ib, out)
    return out if status == 0 else None


def coriolis_matrix(robot: Robot, q: object, qd: object) -> Array | None:
    """The Christoffel ``C(q, q̇)`` (nv, nv) of
    :func:`mtr_dyn.dynamics.euler_lagrange.coriolis_matrix`
    (minus the Hamel term) for one plain state, by :mod:`mtr_dyn.compiled.kernels.coriolis`;
    or None."""
    e = _ready(robot)
    if e is None or not _plain(q, e.q_shape) or not _plain(qd, e.v_shape):
        return None
    from mtr_dyn.compiled.kernels import coriolis as _numba_coriolis

    out = np.empty(e.D_shape)
    return out if _numba_coriolis.coriolis_one(q, qd, e.fb, e.ib, out) == 0 else None


def coriolis_matrix_batch(robot: Robot, q: Array, qd: Array) -> Array | None:
    """:func:`coriolis_matrix` for validated batches q (B, nq), q̇ (B, nv): the same
    compiled entry once per state, (B, nv, nv); or None (no kernels, ball joints, or a
    state the entry refuses: the caller's tensor path then names the error)."""
    e = _ready(robot)
    if e is None or q.shape[0] == 0:
        return None
    from mtr_dyn.compiled.kernels import coriolis as _numba_coriolis

    q = np.ascontiguousarray(q, dtype=np.float64)
    qd = np.ascontiguousarray(qd, dtype=np.float64)
    out = np.empty((q.shape[0],) + e.D_shape)
    return out if _numba_coriolis.coriolis_batch(q, qd, e.fb, e.ib, out) == 0 else None
