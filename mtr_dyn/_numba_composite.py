"""Compiled loop of :mod:`mtr_dyn.composite_inertia` (numba), vectorised across states.

The formulas are those of :mod:`mtr_dyn.composite_inertia` (its docstring derives
them): forward kinematics, every body's world com ``c_b`` and rotational inertia
``𝓘_b = R_b I_b R_bᵀ`` about it, one backward pass combining each subtree into its
parent by the parallel-axis rule about the combined com, then per column j the
force ``F_j = (m J_v,j, 𝓘^c z_j)`` on the composite beyond it and ``D_ij = z_i ·
((c − o_i) × F_v + F_ω)`` (revolute i) or ``z_i · F_v`` (prismatic i) for the columns
i on its root path.

Layout: structure of arrays over a block of ``L`` states. Every work array has the
states last (``z[k, r, l]``), and every innermost loop runs over the ``L`` states of
the block, with the same arithmetic in each lane: LLVM turns those loops into SIMD
instructions (no reassociation is needed, since the lanes are independent states),
and a state's bits do not depend on the block it falls in nor on its lane (strict
IEEE, no fastmath; ``sin``/``cos`` are the same scalar libm calls in every lane).
A tail block shorter than ``L`` is padded with copies of its last state, whose
results are dropped. ``L = 1`` is the per-state loop (a single state, no padding).

1-dof joints and a floating base; arrays C-contiguous float64 / int64. Imported
lazily (extra ``fast``).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from ._numba_kernels import _FAST

#: States per block: 32 lanes fill four AVX-512 (eight AVX2) registers per operation
#: and keep a talos-sized block's work arrays (~300 kB) in L2. Measured at B = 10,000,
#: per state: talos 5.5 / 4.9 / 4.6 µs at 16 / 32 / 64, panda 0.89 / 0.61 / 0.56
#: (64 doubles the compile time).
BLOCK = 32


@njit(nogil=True, fastmath=_FAST)
def _blocks(
    q, L, floating, jpar, jrev, jC, jp, jPa, jaxis, com_local, inertia, parent, carrier,
    sup, nsup, col_rev, mc, wgt, mu, armature, out,
):  # fmt: skip
    """``out[s] = D(q_s)`` (B, nv, nv) in blocks of ``L`` states; ``out`` comes in
    zeroed (only the pairs on one root path are written, the others are 0).

    ``mc[b]``: mass of the subtree of b; combining b into its parent p (bodies from
    the last to the first) ``c_p += wgt[b] (c_b − c_p)``, ``𝓘_p += 𝓘_b + mu[b]
    (|e|² 1 − e eᵀ)`` with ``e = c_b − c_p``, ``wgt[b] = M_b / (M_p + M_b)`` and
    ``mu[b] = M_p M_b / (M_p + M_b)`` (``M_p``: what p holds before b joins).
    """
    B, nq = q.shape
    nb = com_local.shape[0]
    nj = jpar.shape[0]
    nv = col_rev.shape[0]
    off = 6 if floating else 0
    qoff = 7 if floating else 0
    qT = np.empty((nq, L))
    sq = np.empty(L)
    vq = np.empty(L)
    A = np.empty((3, 4, L))
    R = np.empty((nb, 3, 3, L))
    p = np.empty((nb, 3, L))
    cc = np.empty((nb, 3, L))  # com of the body, then of its subtree
    Ic = np.empty((nb, 6, L))  # xx yy zz xy xz yz about cc, world frame
    T = np.empty((3, 3, L))
    z = np.empty((nv, 3, L))
    o = np.empty((nv, 3, L))
    e = np.empty((3, L))
    Fv = np.empty((3, L))
    Fw = np.empty((3, L))
    val = np.empty(L)
    for s0 in range(0, B, L):
        nval = min(L, B - s0)
        for k in range(nq):
            for l in range(L):
                qT[k, l] = q[s0 + min(l, nval - 1), k]
        # ---- forward kinematics (as _numba_kernels._forward, per lane)
        if floating:
            for l in range(L):
                x, y, zq, w = qT[3, l], qT[4, l], qT[5, l], qT[6, l]
                R[0, 0, 0, l] = 1.0 - 2.0 * (y * y + zq * zq)
                R[0, 0, 1, l] = 2.0 * (x * y - zq * w)
                R[0, 0, 2, l] = 2.0 * (x * zq + y * w)
                R[0, 1, 0, l] = 2.0 * (x * y + zq * w)
                R[0, 1, 1, l] = 1.0 - 2.0 * (x * x + zq * zq)
                R[0, 1, 2, l] = 2.0 * (y * zq - x * w)
                R[0, 2, 0, l] = 2.0 * (x * zq - y * w)
                R[0, 2, 1, l] = 2.0 * (y * zq + x * w)
                R[0, 2, 2, l] = 1.0 - 2.0 * (x * x + y * y)
            for a in range(3):  # base columns: R e_a, linear (0..2) then angular (3..5)
                for c in range(3):
                    for l in range(L):
                        p[0, a, l] = qT[a, l]
                        z[a, c, l] = R[0, c, a, l]
                        z[a + 3, c, l] = R[0, c, a, l]
                        o[a, c, l] = qT[c, l]
                        o[a + 3, c, l] = qT[c, l]
        else:
            for r in range(3):
                for l in range(L):
                    p[0, r, l] = 0.0
                for c in range(3):
                    for l in range(L):
                        R[0, r, c, l] = 1.0 if r == c else 0.0
        for j in range(nj):
            par = jpar[j]
            b = j + 1
            k = off + j
            if jrev[j] != 0:  # A = C0 + sin q C1 + (1 − cos q) C2, t = P_p
                for l in range(L):
                    sq[l] = np.sin(qT[qoff + j, l])
                    vq[l] = 1.0 - np.cos(qT[qoff + j, l])
                for r in range(3):
                    for c in range(3):
                        c0, c1, c2 = jC[j, 0, r, c], jC[j, 1, r, c], jC[j, 2, r, c]
                        for l in range(L):
                            A[r, c, l] = c0 + sq[l] * c1 + vq[l] * c2
                    for l in range(L):
                        A[r, 3, l] = jp[j, r]
            else:  # A = C0, t = P_p + q P_R axis
                for r in range(3):
                    for c in range(3):
                        for l in range(L):
                            A[r, c, l] = jC[j, 0, r, c]
                    for l in range(L):
                        A[r, 3, l] = jp[j, r] + qT[qoff + j, l] * jPa[j, r]
            for r in range(3):
                for c in range(3):
                    for l in range(L):
                        R[b, r, c, l] = (
                            R[par, r, 0, l] * A[0, c, l]
                            + R[par, r, 1, l] * A[1, c, l]
                            + R[par, r, 2, l] * A[2, c, l]
                        )
                for l in range(L):
                    p[b, r, l] = p[par, r, l] + (
                        R[par, r, 0, l] * A[0, 3, l]
                        + R[par, r, 1, l] * A[1, 3, l]
                        + R[par, r, 2, l] * A[2, 3, l]
                    )
            a0, a1, a2 = jaxis[j, 0], jaxis[j, 1], jaxis[j, 2]
            for r in range(3):
                for l in range(L):
                    zz = R[b, r, 0, l] * a0 + R[b, r, 1, l] * a1 + R[b, r, 2, l] * a2
                    z[k, r, l] = zz
                    o[k, r, l] = p[b, r, l] if jrev[j] != 0 else p[b, r, l] - zz * qT[qoff + j, l]
        # ---- every body's com and 𝓘_b = R I Rᵀ about it (world frame)
        for b in range(nb):
            for r in range(3):
                x0, x1, x2 = com_local[b, 0], com_local[b, 1], com_local[b, 2]
                for l in range(L):
                    cc[b, r, l] = p[b, r, l] + (
                        R[b, r, 0, l] * x0 + R[b, r, 1, l] * x1 + R[b, r, 2, l] * x2
                    )
                for c in range(3):
                    i0, i1, i2 = inertia[b, 0, c], inertia[b, 1, c], inertia[b, 2, c]
                    for l in range(L):
                        T[r, c, l] = R[b, r, 0, l] * i0 + R[b, r, 1, l] * i1 + R[b, r, 2, l] * i2
            for t in range(6):  # (r, c) = (0,0) (1,1) (2,2) (0,1) (0,2) (1,2)
                r = t if t < 3 else (0 if t < 5 else 1)
                c = t if t < 3 else (1 if t == 3 else 2)
                for l in range(L):
                    Ic[b, t, l] = (
                        T[r, 0, l] * R[b, c, 0, l]
                        + T[r, 1, l] * R[b, c, 1, l]
                        + T[r, 2, l] * R[b, c, 2, l]
                    )
        # ---- subtrees into their parents: parallel axes about the combined com
        for b in range(nb - 1, 0, -1):
            pb = parent[b]
            wb, ub = wgt[b], mu[b]
            for r in range(3):
                for l in range(L):
                    e[r, l] = cc[b, r, l] - cc[pb, r, l]
            for l in range(L):
                e0, e1, e2 = e[0, l], e[1, l], e[2, l]
                cc[pb, 0, l] += wb * e0
                cc[pb, 1, l] += wb * e1
                cc[pb, 2, l] += wb * e2
                Ic[pb, 0, l] += Ic[b, 0, l] + ub * (e1 * e1 + e2 * e2)
                Ic[pb, 1, l] += Ic[b, 1, l] + ub * (e0 * e0 + e2 * e2)
                Ic[pb, 2, l] += Ic[b, 2, l] + ub * (e0 * e0 + e1 * e1)
                Ic[pb, 3, l] += Ic[b, 3, l] - ub * (e0 * e1)
                Ic[pb, 4, l] += Ic[b, 4, l] - ub * (e0 * e2)
                Ic[pb, 5, l] += Ic[b, 5, l] - ub * (e1 * e2)
        # ---- D_ij over the root path of each column j (i ≤ j), mirrored
        for j in range(nv):
            b = carrier[j]
            m = mc[b]
            if col_rev[j]:  # F_v = m z_j × (c − o_j), F_ω = 𝓘^c z_j
                for l in range(L):
                    z0, z1, z2 = z[j, 0, l], z[j, 1, l], z[j, 2, l]
                    d0 = cc[b, 0, l] - o[j, 0, l]
                    d1 = cc[b, 1, l] - o[j, 1, l]
                    d2 = cc[b, 2, l] - o[j, 2, l]
                    Fv[0, l] = m * (z1 * d2 - z2 * d1)
                    Fv[1, l] = m * (z2 * d0 - z0 * d2)
                    Fv[2, l] = m * (z0 * d1 - z1 * d0)
                    Fw[0, l] = Ic[b, 0, l] * z0 + Ic[b, 3, l] * z1 + Ic[b, 4, l] * z2
                    Fw[1, l] = Ic[b, 3, l] * z0 + Ic[b, 1, l] * z1 + Ic[b, 5, l] * z2
                    Fw[2, l] = Ic[b, 4, l] * z0 + Ic[b, 5, l] * z1 + Ic[b, 2, l] * z2
            else:  # F_v = m z_j, F_ω = 0
                for r in range(3):
                    for l in range(L):
                        Fv[r, l] = m * z[j, r, l]
                        Fw[r, l] = 0.0
            for t in range(nsup[b]):
                i = sup[b, t]
                if i > j:
                    break
                if col_rev[i]:  # z_i · ((c − o_i) × F_v + F_ω)
                    for l in range(L):
                        d0 = cc[b, 0, l] - o[i, 0, l]
                        d1 = cc[b, 1, l] - o[i, 1, l]
                        d2 = cc[b, 2, l] - o[i, 2, l]
                        n0 = d1 * Fv[2, l] - d2 * Fv[1, l] + Fw[0, l]
                        n1 = d2 * Fv[0, l] - d0 * Fv[2, l] + Fw[1, l]
                        n2 = d0 * Fv[1, l] - d1 * Fv[0, l] + Fw[2, l]
                        val[l] = z[i, 0, l] * n0 + z[i, 1, l] * n1 + z[i, 2, l] * n2
                else:  # z_i · F_v
                    for l in range(L):
                        val[l] = (
                            z[i, 0, l] * Fv[0, l] + z[i, 1, l] * Fv[1, l] + z[i, 2, l] * Fv[2, l]
                        )
                if i == j:
                    for l in range(nval):
                        out[s0 + l, j, j] = val[l] + armature[j]
                else:
                    for l in range(nval):
                        out[s0 + l, i, j] = val[l]
                        out[s0 + l, j, i] = val[l]


@njit(cache=True, nogil=True, fastmath=_FAST)
def composite_mass_matrix_blocks(
    q, floating, jpar, jrev, jC, jp, jPa, jaxis, com_local, inertia, parent, carrier,
    sup, nsup, col_rev, mc, wgt, mu, armature, out,
):  # fmt: skip
    """:func:`_blocks` with ``L = BLOCK`` (a constant, so the lane loops have a fixed length)."""
    _blocks(
        q, BLOCK, floating, jpar, jrev, jC, jp, jPa, jaxis, com_local, inertia, parent, carrier,
        sup, nsup, col_rev, mc, wgt, mu, armature, out,
    )  # fmt: skip


@njit(cache=True, nogil=True, fastmath=_FAST)
def composite_mass_matrix_states(
    q, floating, jpar, jrev, jC, jp, jPa, jaxis, com_local, inertia, parent, carrier,
    sup, nsup, col_rev, mc, wgt, mu, armature, out,
):  # fmt: skip
    """:func:`_blocks` with ``L = 1``: one state at a time, the same arithmetic per state."""
    _blocks(
        q, 1, floating, jpar, jrev, jC, jp, jPa, jaxis, com_local, inertia, parent, carrier,
        sup, nsup, col_rev, mc, wgt, mu, armature, out,
    )  # fmt: skip
