"""The single-state (B = 1) path: the common call checked cheaply, computed by one compiled entry.

At B = 1 the batch machinery costs more than the arithmetic: on panda the Python
gate (:func:`mtr_dyn.model.state.configuration`, the exit check
:func:`mtr_dyn.model.state.result`), the dispatch rule's environment read, the packing and
numba's typing of ~16 arguments took ~10 of the 12 µs of ``mass_matrix``. Each
function here is tried first by its public function and answers only the common
case: numba available and not switched off, a robot without ball joints, and
inputs that are C-contiguous, writeable float64 vectors of the right length (a
1-D ``numpy.ndarray`` of exactly that dtype object, so a byte-swapped or
subclassed array is not common). Then one compiled entry of
:mod:`mtr_dyn.dynamics.fast.kernels.single` (or :mod:`mtr_dyn.dynamics.fast.kernels.coriolis`)
checks finiteness
and the quaternion norms, computes, and checks that the result is finite.

Every other case, and every failed check, returns None: the caller then runs its
full path, whose gate raises the documented error (the same message as before,
since the same code raises it) or computes the case (lists, integers, float32,
batches, ball joints, ``MTR_DYN_NO_NUMBA=1``). Nothing is planned per call: the
model's flat buffers are built once per Robot and cached like
:func:`mtr_dyn.dynamics.fast.dispatch.packed`. Results equal the batch path: D to the bit (the one
composite-bodies loop of :mod:`mtr_dyn.dynamics.fast.kernels.composite`;
tests/test_single_state_bits.py),
the Jacobian and C(q, q̇) to round-off (their own loops; tests/test_single_state.py).
The bias, τ and q̈ keep their batch path at B = 1 (their kernels are being
rewritten); an entry for them would follow D's.
"""

from __future__ import annotations

import weakref
from dataclasses import dataclass, field
from types import ModuleType

import numpy as np
from numpy.typing import NDArray

from mtr_dyn.dynamics import composite_inertia
from mtr_dyn.dynamics.fast.layout import packed
from mtr_dyn.dynamics.fast.numba_switch import numba_available, numba_switched_off
from mtr_dyn.dynamics.rnea_derivatives import _tree
from mtr_dyn.model.robot import Robot
from mtr_dyn.model.state import QUATERNION_NORM_TOL, quaternion_blocks

Array = NDArray[np.float64]

_F64 = np.dtype(np.float64)
_POINT = (3,)
_ORIGIN = np.zeros(3)  # read by the Jacobian entry, never written

_MODULES: list[ModuleType | None] = []


def _kernels() -> ModuleType | None:
    """:mod:`mtr_dyn.dynamics.fast.kernels.single`, imported on first use; None without numba."""
    if not _MODULES:
        if numba_available():
            from mtr_dyn.dynamics.fast.kernels import single as _numba_single

            _MODULES.append(_numba_single)
        else:
            _MODULES.append(None)
    return _MODULES[0]


@dataclass(slots=True)
class _Entry:
    """Per-robot constants of the single-state path (built once, see :func:`_entry`);
    the shapes are kept as tuples so a call builds none."""

    usable: bool
    q_shape: tuple[int]
    v_shape: tuple[int]
    D_shape: tuple[int, int]
    J_shape: tuple[int, int]
    fb: Array
    ib: NDArray[np.int64]
    kernels: ModuleType | None
    frames: dict[str, tuple[int, Array]] = field(default_factory=dict)


_ENTRIES: dict[int, tuple[weakref.ref[Robot], _Entry]] = {}


def _entry(robot: Robot) -> _Entry:
    """The robot's :class:`_Entry`, cached by id with a weak reference (as ``packed``)."""
    hit = _ENTRIES.get(id(robot))
    if hit is not None and hit[0]() is robot:
        return hit[1]
    usable = not robot.has_ball and _kernels() is not None
    fb, ib = _flatten(robot) if usable else (np.zeros((0, 3)), np.zeros(0, dtype=np.int64))
    nq, nv = robot.nq, robot.nv
    e = _Entry(usable, (nq,), (nv,), (nv, nv), (6, nv), fb, ib, _kernels())
    key = id(robot)
    _ENTRIES[key] = (weakref.ref(robot), e)
    weakref.finalize(robot, _ENTRIES.pop, key, None)
    return e


def _flatten(robot: Robot) -> tuple[Array, NDArray[np.int64]]:
    """``layout.packed(robot)`` as one float64 (rows, 3) and one int64 buffer (layout:
    :data:`mtr_dyn.dynamics.fast.kernels.single._HEADER`)."""
    from mtr_dyn.dynamics.fast.kernels.single import _HEADER

    pk = packed(robot)
    cp = composite_inertia.composites(robot)
    tree = _tree(robot)
    nj, nb = robot.n_joints, len(robot.bodies)
    scalars = np.concatenate(
        [pk.mass, pk.armature, [QUATERNION_NORM_TOL], cp.mass, cp.weight, cp.reduced]
    )
    scalars = np.concatenate([scalars, np.zeros(-scalars.size % 3)])
    rows = [pk.jC.reshape(9 * nj, 3), pk.jp, pk.jPa, pk.jaxis, pk.com,
            pk.inertia.reshape(3 * nb, 3), pk.gravity.reshape(1, 3),
            scalars.reshape(-1, 3)]  # fmt: skip
    quats = np.array([s for s, _ in quaternion_blocks(robot)], dtype=np.int64)
    ints = [pk.jpar, pk.jrev, pk.nsup, pk.col_rev, pk.col_body, quats, pk.sup,
            tree.parent, tree.carrier]  # fmt: skip
    f_start = np.cumsum([0] + [len(a) for a in rows])
    i_start = _HEADER + np.cumsum([0] + [a.size for a in ints])
    head = [int(pk.floating), nj, nb, robot.nv, robot.nq, pk.sup.shape[1],
            *f_start[:-1], *i_start[:7], quats.size, *i_start[7:9]]  # fmt: skip
    assert len(head) == _HEADER
    fb = np.ascontiguousarray(np.concatenate(rows).astype(np.float64))
    ib = np.concatenate([np.array(head, dtype=np.int64)]
                        + [np.ravel(a).astype(np.int64) for a in ints])  # fmt: skip
    return fb, ib


def _plain(x: object, shape: tuple[int, ...]) -> bool:
    """``x`` is a C-contiguous, writeable float64 ndarray of ``shape`` (the compiled
    entries' one specialisation; anything else goes the full path)."""
    if type(x) is not np.ndarray or x.dtype is not _F64 or x.shape != shape:
        return False
    flags = x.flags
    return flags.c_contiguous and flags.writeable


def _ready(robot: Robot) -> _Entry | None:
    hit = _ENTRIES.get(id(robot))  # _entry's cache hit, inlined: this runs at every call
    e = hit[1] if hit is not None and hit[0]() is robot else _entry(robot)
    return e if e.usable and not numba_switched_off() else None


def mass_matrix(robot: Robot, q: object) -> Array | None:
    """``D(q)`` (nv, nv) for one plain state, or None (the caller's full path decides).

    :func:`_ready` and :func:`_plain` written out: two Python calls are ~0.15 µs, a
    tenth of panda's D at B = 1.
    """
    hit = _ENTRIES.get(id(robot))
    e = hit[1] if hit is not None and hit[0]() is robot else _entry(robot)
    if not e.usable or numba_switched_off():
        return None
    if type(q) is not np.ndarray or q.dtype is not _F64 or q.shape != e.q_shape:
        return None
    flags = q.flags
    if not (flags.c_contiguous and flags.writeable):
        return None
    out = np.zeros(e.D_shape)
    return out if e.kernels.mass_matrix_one(q, e.fb, e.ib, out) == 0 else None  # type: ignore[union-attr]


def geometric_jacobian(
    robot: Robot, q: object, link: object, point: object | None
) -> Array | None:
    """The (6, nv) Jacobian of :func:`mtr_dyn.kinematics.jacobian.geometric_jacobian` for one plain
    state (and a plain 3-vector ``point`` if given), or None (checks written out as in
    :func:`mass_matrix`)."""
    hit = _ENTRIES.get(id(robot))
    e = hit[1] if hit is not None and hit[0]() is robot else _entry(robot)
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
    status = e.kernels.jacobian_one(q, fr[0], fr[1], point, e.fb, e.ib, out)  # type: ignore[union-attr]
    return out if status == 0 else None


def coriolis_matrix(robot: Robot, q: object, qd: object) -> Array | None:
    """The Christoffel ``C(q, q̇)`` (nv, nv) of
    :func:`mtr_dyn.dynamics.euler_lagrange.coriolis_matrix`
    (minus the Hamel term) for one plain state, by :mod:`mtr_dyn.dynamics.fast.kernels.coriolis`;
    or None."""
    e = _ready(robot)
    if e is None or not _plain(q, e.q_shape) or not _plain(qd, e.v_shape):
        return None
    from mtr_dyn.dynamics.fast.kernels import coriolis as _numba_coriolis

    out = np.empty(e.D_shape)
    return out if _numba_coriolis.coriolis_one(q, qd, e.fb, e.ib, out) == 0 else None


def coriolis_matrix_batch(robot: Robot, q: Array, qd: Array) -> Array | None:
    """:func:`coriolis_matrix` for validated batches q (B, nq), q̇ (B, nv): the same
    compiled entry once per state, (B, nv, nv); or None (no kernels, ball joints, or a
    state the entry refuses: the caller's tensor path then names the error)."""
    e = _ready(robot)
    if e is None or q.shape[0] == 0:
        return None
    from mtr_dyn.dynamics.fast.kernels import coriolis as _numba_coriolis

    q = np.ascontiguousarray(q, dtype=np.float64)
    qd = np.ascontiguousarray(qd, dtype=np.float64)
    out = np.empty((q.shape[0],) + e.D_shape)
    return out if _numba_coriolis.coriolis_batch(q, qd, e.fb, e.ib, out) == 0 else None
