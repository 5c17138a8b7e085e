"""Live: compiled single-state entries (numba): one state, few arguments, checks inside.

Imported lazily by :mod:`mtr_dyn.compiled.single_state` when numba is installed. At
B = 1 the batch kernels (:mod:`mtr_dyn.compiled.kernels.literal`, ``composite``)
cost more to call than to run: numba types and unboxes each of their ~16 arguments (≈
0.1 µs each), which is as much as panda's whole D. Here the model travels as two buffers
(``fb`` float64 rows of 3, ``ib`` int64: the robot's one packing,
:class:`mtr_dyn.compiled.packing.Packed`; ``ib[:HEADER]`` holds the sizes and
offsets, :data:`mtr_dyn.compiled.packing.HEADER`) and is cut back into views inside
the compiled code (a view costs nanoseconds there). Each entry also does the checks the
Python gate would do:

* ``q`` (and ``v``, ``point``) finite, every quaternion within
  ``QUATERNION_NORM_TOL`` of unit norm (then normalised exactly as
  :func:`mtr_dyn.model.state.configuration` does: ``x / √(((x₀² + x₁²) + x₂²) + x₃²)``, the
  order of numpy's norm, so the normalised q is the same to the bit);
* the result finite.

They return a status instead of raising: 0 = done, 1 = an input is not fit (the caller
runs the full Python gate, which raises the documented error), 2 = the result is
not finite (the caller runs the full path, whose exit check names the inputs). So
every error message stays the one of the full path.

First call. The Jacobian entry does not call a batch kernel: numba links a called
kernel into the caller and optimises it again. D calls the composite loop
``composite.blocks`` (L = 1) on purpose: its bits are then those of the batch
path, and numba compiles it once per process for every caller (the same argument
types). The small helpers (views, checks) are inlined at the numba level
(``inline="always"``): as separately compiled functions each paid numba's fixed
per-function compile and cache cost.

Strict IEEE arithmetic (``FAST`` of the batch kernels), ``cache=True``,
``nogil=True``; arrays C-contiguous float64 / int64.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from mtr_dyn.compiled.kernels.common import FAST, base_rotation, joint_pose
from mtr_dyn.compiled.kernels.composite import blocks

ST_OK = 0
ST_BAD_INPUT = 1
ST_NOT_FINITE = 2


@njit(cache=True, nogil=True, fastmath=FAST, inline="always")
def model(fb, ib):
    """The model arrays of :class:`mtr_dyn.compiled.packing.Packed` as views of the
    buffers.

    ``fb`` is (rows, 3): a run of rows is already a C-contiguous (n, 3) array, so only
    jC, the inertias, the flat scalars and sup need a reshape (each reshape costs
    compile time at every call site: the first call of a cold cache pays it).
    """
    nj, nb, nv, smax = ib[1], ib[2], ib[3], ib[5]
    jC = fb[ib[6] : ib[6] + 9 * nj].reshape((nj, 3, 3, 3))
    jp = fb[ib[7] : ib[7] + nj]
    jPa = fb[ib[8] : ib[8] + nj]
    jaxis = fb[ib[9] : ib[9] + nj]
    com = fb[ib[10] : ib[10] + nb]
    inertia = fb[ib[11] : ib[11] + 3 * nb].reshape((nb, 3, 3))
    gravity = fb[ib[12]]
    flat = fb[ib[13] :].reshape(3 * (fb.shape[0] - ib[13]))
    mass = flat[:nb]
    armature = flat[nb : nb + nv]
    jpar = ib[ib[14] : ib[14] + nj]
    jrev = ib[ib[15] : ib[15] + nj]
    nsup = ib[ib[16] : ib[16] + nb]
    col_rev = ib[ib[17] : ib[17] + nv]
    col_body = ib[ib[18] : ib[18] + nv]
    sup = ib[ib[20] : ib[20] + nb * smax].reshape((nb, smax))
    return (
        jC, jp, jPa, jaxis, mass, com, inertia, armature, gravity,
        jpar, jrev, sup, nsup, col_rev, col_body,
    )  # fmt: skip


@njit(cache=True, nogil=True, fastmath=FAST, inline="always")
def finite(x):
    """True when every entry of the flat array ``x`` is finite."""
    for i in range(x.shape[0]):
        if not math.isfinite(x[i]):  # math, not np: a lighter compile (first call)
            return False
    return True


@njit(cache=True, nogil=True, fastmath=FAST, inline="always")
def state(q, fb, ib, qs):
    """``qs = q`` with every quaternion normalised; False when q is not fit (a
    non-finite entry, a quaternion off unit norm by more than the tolerance)."""
    if not finite(q):
        return False
    for i in range(q.shape[0]):
        qs[i] = q[i]
    nb, nv = ib[2], ib[3]
    t = nb + nv  # the tolerance, after mass and armature in the flat scalars
    tol = fb[ib[13] + t // 3, t % 3]
    for n in range(ib[21]):
        s = ib[ib[19] + n]
        x0, x1, x2, x3 = q[s], q[s + 1], q[s + 2], q[s + 3]
        norm = math.sqrt(((x0 * x0 + x1 * x1) + x2 * x2) + x3 * x3)
        if not abs(norm - 1.0) <= tol:
            return False
        for c in range(4):
            qs[s + c] = q[s + c] / norm
    return True


@njit(cache=True, nogil=True, fastmath=FAST, inline="always")
def finite2(x):
    """True when every entry of the 2-D array ``x`` is finite."""
    for i in range(x.shape[0]):
        if not finite(x[i]):
            return False
    return True


@njit(cache=True, nogil=True, fastmath=FAST, inline="always")
def _composite_model(fb, ib):
    """The arguments of ``composite.blocks`` after ``q, L`` and before ``out``,
    as views of the buffers (the model arrays of :func:`model` that the composite pass
    reads, and ``layout.Composites``'s masses, weights and reduced masses:
    after the tolerance in the flat scalars). Its own function, not :func:`model` plus
    a second one: every view and reshape adds compile time to the first call."""
    nj, nb, nv, smax = ib[1], ib[2], ib[3], ib[5]
    jC = fb[ib[6] : ib[6] + 9 * nj].reshape((nj, 3, 3, 3))
    jp = fb[ib[7] : ib[7] + nj]
    jPa = fb[ib[8] : ib[8] + nj]
    jaxis = fb[ib[9] : ib[9] + nj]
    com = fb[ib[10] : ib[10] + nb]
    inertia = fb[ib[11] : ib[11] + 3 * nb].reshape((nb, 3, 3))
    flat = fb[ib[13] :].reshape(3 * (fb.shape[0] - ib[13]))
    armature = flat[nb : nb + nv]
    s = nb + nv + 1
    mc = flat[s : s + nb]
    wgt = flat[s + nb : s + 2 * nb]
    mu = flat[s + 2 * nb : s + 3 * nb]
    jpar = ib[ib[14] : ib[14] + nj]
    jrev = ib[ib[15] : ib[15] + nj]
    nsup = ib[ib[16] : ib[16] + nb]
    col_rev = ib[ib[17] : ib[17] + nv]
    sup = ib[ib[20] : ib[20] + nb * smax].reshape((nb, smax))
    parent = ib[ib[22] : ib[22] + nb]
    carrier = ib[ib[23] : ib[23] + nv]
    return (
        ib[0] != 0, jpar, jrev, jC, jp, jPa, jaxis, com, inertia, parent, carrier,
        sup, nsup, col_rev, mc, wgt, mu, armature,
    )  # fmt: skip


@njit(cache=True, nogil=True, fastmath=FAST)
def mass_matrix_one(q, fb, ib, out):
    """``out = D(q)`` (nv, nv), ``out`` zeroed on entry; a status (module docstring).

    D by composite bodies: ``composite.blocks`` with ``L = 1``, the loop the
    batch path runs (``composite_inertia.compiled_batch``), called on the normalised
    state as a batch of one, so a state's D has the same bits here and in any batch.
    One routine for both: numba compiles it once per process (the same argument types
    from every caller) and the first D of a cold cache compiles nothing else.
    """
    qs = np.empty((1, q.shape[0]))
    if not state(q, fb, ib, qs[0]):
        return ST_BAD_INPUT
    (floating, jpar, jrev, jC, jp, jPa, jaxis, com, inertia, parent, carrier, sup, nsup,
     col_rev, mc, wgt, mu, armature) = _composite_model(fb, ib)  # fmt: skip
    blocks(
        qs, 1, floating, jpar, jrev, jC, jp, jPa, jaxis, com, inertia, parent, carrier,
        sup, nsup, col_rev, mc, wgt, mu, armature, out.reshape((1, out.shape[0], out.shape[1])),
    )  # fmt: skip
    return ST_OK if finite2(out) else ST_NOT_FINITE


@njit(cache=True, nogil=True, fastmath=FAST)
def jacobian_one(q, body, frame, point, fb, ib, out):
    """``out`` (6, nv), zeroed on entry: the Jacobian of a point fixed on ``body``.

    The point, in the body frame, is ``frame_p + frame_R point`` with ``frame`` (4, 3)
    holding the link frame's ``frame_R`` (rows 0-2) and ``frame_p`` (row 3): the link
    origin for ``point = 0`` (exactly: ``frame_p + 0``). Forward kinematics runs along
    the body's root path only: poses ``T_child = T_parent A_j(q_j)`` by
    ``common.joint_pose``, as in ``common.forward``,
    then the columns ``[z_k × (p − o_k); z_k]`` (revolute), ``[z_k; 0]`` (prismatic)
    and, for a floating base, ``[[R, −[p − p_base]× R], [0, R]]``
    (:mod:`mtr_dyn.kinematics.jacobian`).
    A status.
    """
    floating = ib[0] != 0
    nb, nq = ib[2], q.shape[0]
    w = np.empty(nq + 12 * nb)  # one allocation: q, R, p
    qs = w[:nq]
    if not state(q, fb, ib, qs):
        return ST_BAD_INPUT
    if not finite(point):
        return ST_BAD_INPUT
    jC, jp, jPa, jaxis, _, _, _, _, _, jpar, jrev, sup, nsup, _, _ = model(fb, ib)
    qv = qs
    off = 6 if floating else 0
    qoff = 7 if floating else 0
    R = w[nq : nq + 9 * nb].reshape((nb, 3, 3))
    p = w[nq + 9 * nb : nq + 12 * nb].reshape((nb, 3))
    if floating:
        base_rotation(qv, R)
        for a in range(3):
            p[0, a] = qv[a]
    else:
        for r in range(3):
            p[0, r] = 0.0
            for c in range(3):
                R[0, r, c] = 1.0 if r == c else 0.0
    ns = nsup[body]
    for i in range(off, ns):  # the root path's joints, parents first
        j = sup[body, i] - off
        par, b = jpar[j], j + 1
        t0, t1, t2 = joint_pose(qv[qoff + j], jrev[j] != 0, jC[j], jp[j], jPa[j], R[par], R[b])
        for r in range(3):
            p[b, r] = p[par, r] + R[par, r, 0] * t0 + R[par, r, 1] * t1 + R[par, r, 2] * t2
    # The point in the world: p_b + R_b (frame_p [+ frame_R point]).
    l0 = frame[3, 0] + (frame[0, 0] * point[0] + frame[0, 1] * point[1] + frame[0, 2] * point[2])
    l1 = frame[3, 1] + (frame[1, 0] * point[0] + frame[1, 1] * point[1] + frame[1, 2] * point[2])
    l2 = frame[3, 2] + (frame[2, 0] * point[0] + frame[2, 1] * point[1] + frame[2, 2] * point[2])
    Rb = R[body]
    pw0 = p[body, 0] + (Rb[0, 0] * l0 + Rb[0, 1] * l1 + Rb[0, 2] * l2)
    pw1 = p[body, 1] + (Rb[1, 0] * l0 + Rb[1, 1] * l1 + Rb[1, 2] * l2)
    pw2 = p[body, 2] + (Rb[2, 0] * l0 + Rb[2, 1] * l1 + Rb[2, 2] * l2)
    if floating:
        d0, d1, d2 = pw0 - p[0, 0], pw1 - p[0, 1], pw2 - p[0, 2]
        for c in range(3):
            r0, r1, r2 = R[0, 0, c], R[0, 1, c], R[0, 2, c]  # R e_c
            out[0, c], out[1, c], out[2, c] = r0, r1, r2
            out[3, 3 + c], out[4, 3 + c], out[5, 3 + c] = r0, r1, r2
            # −[d]× R e_c = (R e_c) × d
            out[0, 3 + c] = r1 * d2 - r2 * d1
            out[1, 3 + c] = r2 * d0 - r0 * d2
            out[2, 3 + c] = r0 * d1 - r1 * d0
    for i in range(off, ns):
        k = sup[body, i]
        j = k - off
        b = j + 1
        z0 = R[b, 0, 0] * jaxis[j, 0] + R[b, 0, 1] * jaxis[j, 1] + R[b, 0, 2] * jaxis[j, 2]
        z1 = R[b, 1, 0] * jaxis[j, 0] + R[b, 1, 1] * jaxis[j, 1] + R[b, 1, 2] * jaxis[j, 2]
        z2 = R[b, 2, 0] * jaxis[j, 0] + R[b, 2, 1] * jaxis[j, 1] + R[b, 2, 2] * jaxis[j, 2]
        if jrev[j] != 0:  # o_k = p_b: the joint frame's origin
            e0, e1, e2 = pw0 - p[b, 0], pw1 - p[b, 1], pw2 - p[b, 2]
            out[0, k] = z1 * e2 - z2 * e1
            out[1, k] = z2 * e0 - z0 * e2
            out[2, k] = z0 * e1 - z1 * e0
            out[3, k], out[4, k], out[5, k] = z0, z1, z2
        else:
            out[0, k], out[1, k], out[2, k] = z0, z1, z2
    return ST_OK if finite2(out) else ST_NOT_FINITE

