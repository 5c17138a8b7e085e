"""Live: the numba helpers every kernel shares: the joint-pose step, forward kinematics,
world inertias, com Jacobian columns, the per-body D rows and the column rates.

One compiled copy of each (``cache=True``): the joint-pose step :func:`joint_pose` is
the one the per-state kernels call (:func:`forward` for the literal, terms, C(q, q̇) and
derivative kernels, the single-state Jacobian, the Newton-Euler recursion of
:mod:`mtr_dyn.compiled.kernels.rnea`), inlined at the numba level
(``inline="always"``: a call per joint would cost more than its arithmetic). The
states-innermost composite loop (:mod:`mtr_dyn.compiled.kernels.composite`) keeps its
own copy; its docstring says why.

Arrays C-contiguous float64 / int64; strict IEEE arithmetic (:data:`FAST`).
"""

from __future__ import annotations

import numpy as np
from numba import njit

# Floating-point licence of the kernels: none (strict IEEE). With "reassoc" LLVM
# vectorised the dot products, and the result then depended on which specialisation
# ran (a freshly compiled one or one loaded from the cache gave sums that differed
# in the last bits): `--jobs 2` no longer reproduced `--jobs 1` exactly. Strict
# arithmetic costs about 7 % (talos D 8.6 -> 9.3 µs per state) and makes every run
# of the same state give the same bits.
FAST: set[str] = set()


@njit(cache=True, nogil=True, fastmath=FAST)
def base_rotation(q, R):
    """``R[0]`` from the base quaternion ``q[3:7] = (x, y, z, w)`` (unit, validated)."""
    x, y, zq, w = q[3], q[4], q[5], q[6]
    R[0, 0, 0] = 1.0 - 2.0 * (y * y + zq * zq)
    R[0, 0, 1] = 2.0 * (x * y - zq * w)
    R[0, 0, 2] = 2.0 * (x * zq + y * w)
    R[0, 1, 0] = 2.0 * (x * y + zq * w)
    R[0, 1, 1] = 1.0 - 2.0 * (x * x + zq * zq)
    R[0, 1, 2] = 2.0 * (y * zq - x * w)
    R[0, 2, 0] = 2.0 * (x * zq - y * w)
    R[0, 2, 1] = 2.0 * (y * zq + x * w)
    R[0, 2, 2] = 1.0 - 2.0 * (x * x + y * y)


@njit(cache=True, nogil=True, fastmath=FAST, inline="always")
def joint_pose(qj, rev, Cj, tj, aj, Rp, Rc):
    """The joint-pose step: ``Rc = Rp A_j(q_j)``, and the child origin's offset ``t_j``
    in the parent frame, returned (the caller places it: ``p_c = p_p + Rp t_j``, or
    ``r = Rp t_j`` for relative vectors).

    ``Cj = jC[j] = (P_R, P_R K, P_R K²)`` (``K = [axis_j]×``), ``tj = jp[j] = P_p``,
    ``aj = jPa[j] = P_R axis_j``: the joint rotation is ``A = P_R + sin q P_R K +
    (1 − cos q) P_R K²`` and ``t = P_p`` (revolute), ``A = P_R`` and ``t = P_p + q P_R
    axis`` (prismatic). Every sum runs left to right, as written: the one operation
    order of every kernel that calls it (strict IEEE, so the same bits everywhere).
    """
    if rev:
        sq = np.sin(qj)
        vq = 1.0 - np.cos(qj)
        for c in range(3):  # column c of A, then column c of Rc = Rp A
            a0 = Cj[0, 0, c] + sq * Cj[1, 0, c] + vq * Cj[2, 0, c]
            a1 = Cj[0, 1, c] + sq * Cj[1, 1, c] + vq * Cj[2, 1, c]
            a2 = Cj[0, 2, c] + sq * Cj[1, 2, c] + vq * Cj[2, 2, c]
            for r in range(3):
                Rc[r, c] = Rp[r, 0] * a0 + Rp[r, 1] * a1 + Rp[r, 2] * a2
        return tj[0], tj[1], tj[2]
    for c in range(3):
        a0, a1, a2 = Cj[0, 0, c], Cj[0, 1, c], Cj[0, 2, c]
        for r in range(3):
            Rc[r, c] = Rp[r, 0] * a0 + Rp[r, 1] * a1 + Rp[r, 2] * a2
    return tj[0] + qj * aj[0], tj[1] + qj * aj[1], tj[2] + qj * aj[2]


@njit(cache=True, nogil=True, fastmath=FAST)
def forward(q, floating, jpar, jrev, jC, jp, jPa, jaxis, com_local, R, p, com, z, o):
    """World-frame ``R_b``, ``p_b``, ``c_b`` of every body and ``z_k``, ``o_k`` of every column.

    ``T_child = T_parent A_j(q_j)`` by :func:`joint_pose` per joint (its docstring has
    ``jC``, ``jp``, ``jPa``), ``p_c = p_p + R_p t_j``; then ``z_k = R_c axis_j`` and
    ``o_k = p_c`` (revolute) or ``p_c − z_k q_j`` (prismatic); base columns: ``R e_a``
    through the base origin.
    """
    nj = jpar.shape[0]
    nb = com_local.shape[0]
    off = 6 if floating else 0
    qoff = 7 if floating else 0
    if floating:
        base_rotation(q, R)
        for a in range(3):  # base columns: R e_a, linear (0..2) then angular (3..5)
            p[0, a] = q[a]
            for c in range(3):
                z[a, c] = R[0, c, a]
                z[a + 3, c] = R[0, c, a]
                o[a, c] = q[c]
                o[a + 3, c] = q[c]
    else:
        for r in range(3):
            p[0, r] = 0.0
            for c in range(3):
                R[0, r, c] = 1.0 if r == c else 0.0
    for j in range(nj):
        par = jpar[j]
        qj = q[qoff + j]
        rev = jrev[j] != 0
        b = j + 1
        t0, t1, t2 = joint_pose(qj, rev, jC[j], jp[j], jPa[j], R[par], R[b])
        for r in range(3):
            p[b, r] = p[par, r] + R[par, r, 0] * t0 + R[par, r, 1] * t1 + R[par, r, 2] * t2
        k = off + j
        for r in range(3):
            zz = R[b, r, 0] * jaxis[j, 0] + R[b, r, 1] * jaxis[j, 1] + R[b, r, 2] * jaxis[j, 2]
            z[k, r] = zz
            o[k, r] = p[b, r] if rev else p[b, r] - zz * qj
    for b in range(nb):
        for r in range(3):
            com[b, r] = (
                p[b, r]
                + R[b, r, 0] * com_local[b, 0]
                + R[b, r, 1] * com_local[b, 1]
                + R[b, r, 2] * com_local[b, 2]
            )


@njit(cache=True, nogil=True, fastmath=FAST)
def world_inertia(R, b, inertia, out):
    """``out = R_b I_b R_bᵀ`` (3 x 3), no temporaries (called once per body and state)."""
    for r in range(3):
        x0, x1, x2 = R[b, r, 0], R[b, r, 1], R[b, r, 2]
        t0 = x0 * inertia[b, 0, 0] + x1 * inertia[b, 1, 0] + x2 * inertia[b, 2, 0]
        t1 = x0 * inertia[b, 0, 1] + x1 * inertia[b, 1, 1] + x2 * inertia[b, 2, 1]
        t2 = x0 * inertia[b, 0, 2] + x1 * inertia[b, 1, 2] + x2 * inertia[b, 2, 2]
        for c in range(3):
            out[r, c] = t0 * R[b, c, 0] + t1 * R[b, c, 1] + t2 * R[b, c, 2]


@njit(cache=True, nogil=True, fastmath=FAST)
def twists(z, o, col_rev, S):
    """``S[k]`` (nv, 6): column k as a world twist at the world origin, angular first:
    ``(z_k, o_k × z_k)`` (revolute) or ``(0, z_k)`` (prismatic)."""
    for k in range(col_rev.shape[0]):
        if col_rev[k]:
            S[k, 0], S[k, 1], S[k, 2] = z[k, 0], z[k, 1], z[k, 2]
            S[k, 3] = o[k, 1] * z[k, 2] - o[k, 2] * z[k, 1]
            S[k, 4] = o[k, 2] * z[k, 0] - o[k, 0] * z[k, 2]
            S[k, 5] = o[k, 0] * z[k, 1] - o[k, 1] * z[k, 0]
        else:
            S[k, 0] = S[k, 1] = S[k, 2] = 0.0
            S[k, 3], S[k, 4], S[k, 5] = z[k, 0], z[k, 1], z[k, 2]


@njit(cache=True, nogil=True, fastmath=FAST)
def columns(b, sup, nsup, col_rev, z, o, com, J):
    """Com Jacobian columns of body b into ``J[i] = (J_v, J_ω)`` for its support entries."""
    for i in range(nsup[b]):
        k = sup[b, i]
        z0, z1, z2 = z[k, 0], z[k, 1], z[k, 2]
        if col_rev[k]:
            d0 = com[b, 0] - o[k, 0]
            d1 = com[b, 1] - o[k, 1]
            d2 = com[b, 2] - o[k, 2]
            J[i, 0] = z1 * d2 - z2 * d1
            J[i, 1] = z2 * d0 - z0 * d2
            J[i, 2] = z0 * d1 - z1 * d0
            J[i, 3] = z0
            J[i, 4] = z1
            J[i, 5] = z2
        else:
            J[i, 0] = z0
            J[i, 1] = z1
            J[i, 2] = z2
            J[i, 3] = 0.0
            J[i, 4] = 0.0
            J[i, 5] = 0.0


@njit(cache=True, nogil=True, fastmath=FAST)
def mass_rows(b, ns, sup, m, Iw, J, FT, row, D):
    """``D += J_bᵀ M_b J_b`` on the lower triangle of body b's support columns."""
    for i in range(ns):
        FT[0, i] = m * J[i, 0]
        FT[1, i] = m * J[i, 1]
        FT[2, i] = m * J[i, 2]
        for r in range(3):
            FT[3 + r, i] = Iw[r, 0] * J[i, 3] + Iw[r, 1] * J[i, 4] + Iw[r, 2] * J[i, 5]
    for i in range(ns):
        x0, x1, x2, x3, x4, x5 = J[i, 0], J[i, 1], J[i, 2], J[i, 3], J[i, 4], J[i, 5]
        for jj in range(i + 1):
            row[jj] = (
                x0 * FT[0, jj] + x1 * FT[1, jj] + x2 * FT[2, jj]
                + x3 * FT[3, jj] + x4 * FT[4, jj] + x5 * FT[5, jj]
            )
        Dr = D[sup[b, i]]
        for jj in range(i + 1):
            Dr[sup[b, jj]] += row[jj]


@njit(cache=True, nogil=True, fastmath=FAST)
def rates(vs, nb, nv, sup, nsup, col_body, Jall, z, o, com, w, cd, zd, od):
    """Body velocities ``ω_b = Σ J_ω,k v_k``, ``ċ_b = Σ J_v,k v_k`` and the column rates
    ``ż_k = ω_β × z_k``, ``ȯ_k = ċ_β + ω_β × (o_k − c_β)`` (world; β = ``col_body[k]``)."""
    for b in range(nb):
        for c in range(3):
            cd[b, c] = 0.0
            w[b, c] = 0.0
        for i in range(nsup[b]):
            vk = vs[sup[b, i]]
            for c in range(3):
                cd[b, c] += Jall[b, i, c] * vk
                w[b, c] += Jall[b, i, 3 + c] * vk
    for k in range(nv):
        be = col_body[k]
        w0, w1, w2 = w[be, 0], w[be, 1], w[be, 2]
        zd[k, 0] = w1 * z[k, 2] - w2 * z[k, 1]
        zd[k, 1] = w2 * z[k, 0] - w0 * z[k, 2]
        zd[k, 2] = w0 * z[k, 1] - w1 * z[k, 0]
        r0 = o[k, 0] - com[be, 0]
        r1 = o[k, 1] - com[be, 1]
        r2 = o[k, 2] - com[be, 2]
        od[k, 0] = cd[be, 0] + w1 * r2 - w2 * r1
        od[k, 1] = cd[be, 1] + w2 * r0 - w0 * r2
        od[k, 2] = cd[be, 2] + w0 * r1 - w1 * r0
