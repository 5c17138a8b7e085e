"""Live: the compiled loop of :mod:`mtr_dyn.dynamics.composite_inertia`, vectorised across states.

The formulas are those of :mod:`mtr_dyn.dynamics.composite_inertia` (its docstring derives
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

Its own joint-pose step: the one exception to the shared step
:func:`mtr_dyn.compiled.kernels.common.joint_pose`. The shared step works on one
state's (3, 3) rotations; here every quantity is a lane vector (``R[b, r, c, l]``), the
step is unrolled into scalars hoisted out of the lane loop, and a revolute and a
prismatic joint run the same lane loop (``sin q``, ``1 − cos q`` and ``q`` per lane,
zero where they do not apply), so that the loop has no branch per lane and vectorises.
Calling the per-state step per lane would undo that layout. Its arithmetic also differs
from the shared step's (``p_c = p_p + (R_p t)``, ``o = p − z · 0`` for a revolute joint,
``C0 + 0 · C1 + 0 · C2`` for a prismatic one), so merging would change D's bits, which
the single-state entry (:func:`mtr_dyn.compiled.kernels.single.mass_matrix_one`,
this loop with ``L = 1``) and the batch path share by construction.

1-dof joints and a floating base; arrays C-contiguous float64 / int64. Imported
lazily (extra ``fast``).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from mtr_dyn.compiled.kernels.common import FAST

#: States per block: 32 lanes fill four AVX-512 (eight AVX2) registers per operation
#: and keep a talos-sized block's work arrays (~300 kB) in L2. Measured at B = 10,000,
#: per state: talos 5.5 / 4.9 / 4.6 µs at 16 / 32 / 64, panda 0.89 / 0.61 / 0.56
#: (64 doubles the compile time).
BLOCK = 32


@njit(nogil=True, fastmath=FAST)
def blocks(
    q, L, floating, jpar, jrev, jC, jp, jPa, jaxis, com_local, inertia, parent, carrier,
    sup, nsup, col_rev, mc, wgt, mu, armature, out,
):  # fmt: skip
    """``out[s] = D(q_s)`` (B, nv, nv) in blocks of ``L`` states; ``out`` comes in
    zeroed (only the pairs on one root path are written, the others are 0).

    ``mc[b]``: mass of the subtree of b; combining b into its parent p (bodies from
    the last to the first) ``c_p += wgt[b] (c_b − c_p)``, ``𝓘_p += 𝓘_b + mu[b]
    (|e|² 1 − e eᵀ)`` with ``e = c_b − c_p``, ``wgt[b] = M_b / (M_p + M_b)`` and
    ``mu[b] = M_p M_b / (M_p + M_b)`` (``M_p``: what p holds before b joins).
    Each stage is one loop over the lanes per joint, body or pair, with the model's
    constants hoisted into scalars (fewer, longer loops: faster, and quicker to compile).
    """
    B, nq = q.shape
    nb = com_local.shape[0]
    nj = jpar.shape[0]
    nv = col_rev.shape[0]
    off = 6 if floating else 0
    qoff = 7 if floating else 0
    qT = np.empty((nq, L))
    sq = np.empty(L)  # sin q (revolute), 0 (prismatic)
    vq = np.empty(L)  # 1 − cos q (revolute), 0 (prismatic)
    tq = np.empty(L)  # 0 (revolute), q (prismatic)
    R = np.empty((nb, 3, 3, L))
    p = np.empty((nb, 3, L))
    cc = np.empty((nb, 3, L))  # com of the body, then of its subtree
    Ic = np.empty((nb, 6, L))  # xx yy zz xy xz yz about cc, world frame
    z = np.empty((nv, 3, L))
    o = np.empty((nv, 3, L))
    Fv = np.empty((3, L))
    Fw = np.empty((3, L))
    val = np.empty(L)
    for s0 in range(0, B, L):
        nval = min(L, B - s0)
        for k in range(nq):
            for l in range(L):
                qT[k, l] = q[s0 + min(l, nval - 1), k]
        # ---- forward kinematics: the root, then T_child = T_parent A_j(q_j)
        if floating:
            for l in range(L):
                x, y, zq, w = qT[3, l], qT[4, l], qT[5, l], qT[6, l]
                r00 = 1.0 - 2.0 * (y * y + zq * zq)
                r01 = 2.0 * (x * y - zq * w)
                r02 = 2.0 * (x * zq + y * w)
                r10 = 2.0 * (x * y + zq * w)
                r11 = 1.0 - 2.0 * (x * x + zq * zq)
                r12 = 2.0 * (y * zq - x * w)
                r20 = 2.0 * (x * zq - y * w)
                r21 = 2.0 * (y * zq + x * w)
                r22 = 1.0 - 2.0 * (x * x + y * y)
                R[0, 0, 0, l], R[0, 0, 1, l], R[0, 0, 2, l] = r00, r01, r02
                R[0, 1, 0, l], R[0, 1, 1, l], R[0, 1, 2, l] = r10, r11, r12
                R[0, 2, 0, l], R[0, 2, 1, l], R[0, 2, 2, l] = r20, r21, r22
                p0, p1, p2 = qT[0, l], qT[1, l], qT[2, l]
                p[0, 0, l], p[0, 1, l], p[0, 2, l] = p0, p1, p2
                # base columns: R e_a, linear (0..2) then angular (3..5), through p
                z[0, 0, l], z[0, 1, l], z[0, 2, l] = r00, r10, r20
                z[1, 0, l], z[1, 1, l], z[1, 2, l] = r01, r11, r21
                z[2, 0, l], z[2, 1, l], z[2, 2, l] = r02, r12, r22
                z[3, 0, l], z[3, 1, l], z[3, 2, l] = r00, r10, r20
                z[4, 0, l], z[4, 1, l], z[4, 2, l] = r01, r11, r21
                z[5, 0, l], z[5, 1, l], z[5, 2, l] = r02, r12, r22
                for a in range(6):
                    o[a, 0, l], o[a, 1, l], o[a, 2, l] = p0, p1, p2
        else:
            for r in range(3):
                for c in range(3):
                    for l in range(L):
                        R[0, r, c, l] = 1.0 if r == c else 0.0
                for l in range(L):
                    p[0, r, l] = 0.0
        for j in range(nj):
            par = jpar[j]
            b = j + 1
            k = off + j
            if jrev[j] != 0:  # A = C0 + sin q C1 + (1 − cos q) C2, t = P_p
                for l in range(L):
                    sq[l] = np.sin(qT[qoff + j, l])
                    vq[l] = 1.0 - np.cos(qT[qoff + j, l])
                    tq[l] = 0.0
            else:  # A = C0, t = P_p + q P_R axis (C1, C2 times exact zeros)
                for l in range(L):
                    sq[l] = 0.0
                    vq[l] = 0.0
                    tq[l] = qT[qoff + j, l]
            C000, C001, C002 = jC[j, 0, 0, 0], jC[j, 0, 0, 1], jC[j, 0, 0, 2]
            C010, C011, C012 = jC[j, 0, 1, 0], jC[j, 0, 1, 1], jC[j, 0, 1, 2]
            C020, C021, C022 = jC[j, 0, 2, 0], jC[j, 0, 2, 1], jC[j, 0, 2, 2]
            C100, C101, C102 = jC[j, 1, 0, 0], jC[j, 1, 0, 1], jC[j, 1, 0, 2]
            C110, C111, C112 = jC[j, 1, 1, 0], jC[j, 1, 1, 1], jC[j, 1, 1, 2]
            C120, C121, C122 = jC[j, 1, 2, 0], jC[j, 1, 2, 1], jC[j, 1, 2, 2]
            C200, C201, C202 = jC[j, 2, 0, 0], jC[j, 2, 0, 1], jC[j, 2, 0, 2]
            C210, C211, C212 = jC[j, 2, 1, 0], jC[j, 2, 1, 1], jC[j, 2, 1, 2]
            C220, C221, C222 = jC[j, 2, 2, 0], jC[j, 2, 2, 1], jC[j, 2, 2, 2]
            t0, t1, t2 = jp[j, 0], jp[j, 1], jp[j, 2]
            u0, u1, u2 = jPa[j, 0], jPa[j, 1], jPa[j, 2]
            a0, a1, a2 = jaxis[j, 0], jaxis[j, 1], jaxis[j, 2]
            for l in range(L):
                sl, vl, tl = sq[l], vq[l], tq[l]
                A00 = C000 + sl * C100 + vl * C200
                A01 = C001 + sl * C101 + vl * C201
                A02 = C002 + sl * C102 + vl * C202
                A10 = C010 + sl * C110 + vl * C210
                A11 = C011 + sl * C111 + vl * C211
                A12 = C012 + sl * C112 + vl * C212
                A20 = C020 + sl * C120 + vl * C220
                A21 = C021 + sl * C121 + vl * C221
                A22 = C022 + sl * C122 + vl * C222
                A03 = t0 + tl * u0
                A13 = t1 + tl * u1
                A23 = t2 + tl * u2
                P00, P01, P02 = R[par, 0, 0, l], R[par, 0, 1, l], R[par, 0, 2, l]
                P10, P11, P12 = R[par, 1, 0, l], R[par, 1, 1, l], R[par, 1, 2, l]
                P20, P21, P22 = R[par, 2, 0, l], R[par, 2, 1, l], R[par, 2, 2, l]
                Q00 = P00 * A00 + P01 * A10 + P02 * A20
                R[b, 0, 0, l] = Q00
                Q01 = P00 * A01 + P01 * A11 + P02 * A21
                R[b, 0, 1, l] = Q01
                Q02 = P00 * A02 + P01 * A12 + P02 * A22
                R[b, 0, 2, l] = Q02
                Q10 = P10 * A00 + P11 * A10 + P12 * A20
                R[b, 1, 0, l] = Q10
                Q11 = P10 * A01 + P11 * A11 + P12 * A21
                R[b, 1, 1, l] = Q11
                Q12 = P10 * A02 + P11 * A12 + P12 * A22
                R[b, 1, 2, l] = Q12
                Q20 = P20 * A00 + P21 * A10 + P22 * A20
                R[b, 2, 0, l] = Q20
                Q21 = P20 * A01 + P21 * A11 + P22 * A21
                R[b, 2, 1, l] = Q21
                Q22 = P20 * A02 + P21 * A12 + P22 * A22
                R[b, 2, 2, l] = Q22
                x0 = p[par, 0, l] + (P00 * A03 + P01 * A13 + P02 * A23)
                p[b, 0, l] = x0
                x1 = p[par, 1, l] + (P10 * A03 + P11 * A13 + P12 * A23)
                p[b, 1, l] = x1
                x2 = p[par, 2, l] + (P20 * A03 + P21 * A13 + P22 * A23)
                p[b, 2, l] = x2
                w0 = Q00 * a0 + Q01 * a1 + Q02 * a2
                z[k, 0, l] = w0
                o[k, 0, l] = x0 - w0 * tl
                w1 = Q10 * a0 + Q11 * a1 + Q12 * a2
                z[k, 1, l] = w1
                o[k, 1, l] = x1 - w1 * tl
                w2 = Q20 * a0 + Q21 * a1 + Q22 * a2
                z[k, 2, l] = w2
                o[k, 2, l] = x2 - w2 * tl
        # ---- every body's com and 𝓘_b = R I Rᵀ about it (world frame)
        for b in range(nb):
            y0, y1, y2 = com_local[b, 0], com_local[b, 1], com_local[b, 2]
            I00, I01, I02 = inertia[b, 0, 0], inertia[b, 0, 1], inertia[b, 0, 2]
            I10, I11, I12 = inertia[b, 1, 0], inertia[b, 1, 1], inertia[b, 1, 2]
            I20, I21, I22 = inertia[b, 2, 0], inertia[b, 2, 1], inertia[b, 2, 2]
            for l in range(L):
                P00, P01, P02 = R[b, 0, 0, l], R[b, 0, 1, l], R[b, 0, 2, l]
                P10, P11, P12 = R[b, 1, 0, l], R[b, 1, 1, l], R[b, 1, 2, l]
                P20, P21, P22 = R[b, 2, 0, l], R[b, 2, 1, l], R[b, 2, 2, l]
                cc[b, 0, l] = p[b, 0, l] + (P00 * y0 + P01 * y1 + P02 * y2)
                cc[b, 1, l] = p[b, 1, l] + (P10 * y0 + P11 * y1 + P12 * y2)
                cc[b, 2, l] = p[b, 2, l] + (P20 * y0 + P21 * y1 + P22 * y2)
                T00 = P00 * I00 + P01 * I10 + P02 * I20
                T01 = P00 * I01 + P01 * I11 + P02 * I21
                T02 = P00 * I02 + P01 * I12 + P02 * I22
                T10 = P10 * I00 + P11 * I10 + P12 * I20
                T11 = P10 * I01 + P11 * I11 + P12 * I21
                T12 = P10 * I02 + P11 * I12 + P12 * I22
                T20 = P20 * I00 + P21 * I10 + P22 * I20
                T21 = P20 * I01 + P21 * I11 + P22 * I21
                T22 = P20 * I02 + P21 * I12 + P22 * I22
                Ic[b, 0, l] = T00 * P00 + T01 * P01 + T02 * P02
                Ic[b, 1, l] = T10 * P10 + T11 * P11 + T12 * P12
                Ic[b, 2, l] = T20 * P20 + T21 * P21 + T22 * P22
                Ic[b, 3, l] = T00 * P10 + T01 * P11 + T02 * P12
                Ic[b, 4, l] = T00 * P20 + T01 * P21 + T02 * P22
                Ic[b, 5, l] = T10 * P20 + T11 * P21 + T12 * P22
        # ---- subtrees into their parents: parallel axes about the combined com
        for b in range(nb - 1, 0, -1):
            pb = parent[b]
            wb, ub = wgt[b], mu[b]
            for l in range(L):
                e0 = cc[b, 0, l] - cc[pb, 0, l]
                e1 = cc[b, 1, l] - cc[pb, 1, l]
                e2 = cc[b, 2, l] - cc[pb, 2, l]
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


@njit(cache=True, nogil=True, fastmath=FAST)
def composite_mass_matrix_blocks(
    q, floating, jpar, jrev, jC, jp, jPa, jaxis, com_local, inertia, parent, carrier,
    sup, nsup, col_rev, mc, wgt, mu, armature, out,
):  # fmt: skip
    """:func:`blocks` with ``L = BLOCK`` (a constant, so the lane loops have a fixed length)."""
    blocks(
        q, BLOCK, floating, jpar, jrev, jC, jp, jPa, jaxis, com_local, inertia, parent, carrier,
        sup, nsup, col_rev, mc, wgt, mu, armature, out,
    )  # fmt: skip


@njit(cache=True, nogil=True, fastmath=FAST)
def composite_mass_matrix_states(
    q, floating, jpar, jrev, jC, jp, jPa, jaxis, com_local, inertia, parent, carrier,
    sup, nsup, col_rev, mc, wgt, mu, armature, out,
):  # fmt: skip
    """:func:`blocks` with ``L = 1``: one state at a time, the same arithmetic per state."""
    blocks(
        q, 1, floating, jpar, jrev, jC, jp, jPa, jaxis, com_local, inertia, parent, carrier,
        sup, nsup, col_rev, mc, wgt, mu, armature, out,
    )  # fmt: skip
