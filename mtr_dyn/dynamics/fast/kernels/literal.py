"""Compiled per-state loops of the fast path (numba): the lecture's formulas, state by state.

Imported lazily by :mod:`mtr_dyn.dynamics.fast.dispatch` and only when numba is installed (extra
``fast``); nothing else imports this module. The mathematics is that of
:mod:`mtr_dyn.dynamics.fast.dispatch` (see its docstring), written as scalar loops over one state
at a time, so no numpy call is paid per joint or per group:

* forward kinematics ``T_child = T_parent A_j(q_j)`` with
  ``A_j = P (I + sin q K̂ + (1 − cos q) K̂²)`` (revolute) or ``P`` shifted by
  ``q axis`` (prismatic), ``P`` the joint placement; then the column axes ``z_k`` and
  origins ``o_k`` of every entry of v (base columns: ``R e_a`` through the base
  origin);
* per body b, over its support columns only (a padded list per body): the com
  Jacobian columns ``J_v,k = z_k × (c_b − o_k)`` and ``J_ω,k = z_k`` (revolute) or
  ``J_v,k = z_k``, ``J_ω,k = 0`` (prismatic); ``F_k = (m_b J_v,k, 𝓘_b J_ω,k)`` with
  ``𝓘_b = R_b I_b R_bᵀ``; ``D_ij += J_i · F_j`` on the lower triangle (the lecture's
  ``D = Σ_b m J_vᵀ J_v + J_ωᵀ R I Rᵀ J_ω``), mirrored at the end, armature added;
* the bias ``Σ_b J_bᵀ F_b`` with ``F_b = (m_b (J̇_vb q̇ + J_vb q̈ − g),
  𝓘_b (J̇_ωb q̇ + J_ωb q̈) + ω_b × 𝓘_b ω_b)`` and the exact column rates
  ``ż_k = ω_β × z_k``, ``ȯ_k = ċ_β + ω_β × (o_k − c_β)`` (β: the body carrying axis
  k). This is the Christoffel contraction ``Ḋ q̇ − ½ ∂(q̇ᵀ D q̇)/∂q`` (plus g, plus
  ``D q̈``); for a floating base the base columns move with the base, which makes
  the same sum the Christoffel term minus the Boltzmann-Hamel term, as in the numpy
  path.

Two kernels (``mass_matrix_batch``, ``bias_batch``; gravity is ``bias_batch`` with
the velocity terms switched off) and three helpers, all ``cache=True`` so that the
machine code is compiled once per installation (and again when this file
changes). Single-threaded: one state after another, like a Python loop over
Pinocchio calls.

Array arguments must be C-contiguous float64 / int64 (the caller makes them so);
every other layout would compile a second specialisation.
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
_FAST: set[str] = set()


@njit(cache=True, nogil=True, fastmath=_FAST)
def _base_rotation(q, R):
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


@njit(cache=True, nogil=True, fastmath=_FAST)
def _forward(q, floating, jpar, jrev, jC, jp, jPa, jaxis, com_local, A, R, p, com, z, o):
    """World-frame ``R_b``, ``p_b``, ``c_b`` of every body and ``z_k``, ``o_k`` of every column.

    ``jC[j] = (P_R, P_R K, P_R K²)`` with ``K = [axis_j]×``, ``jp[j] = P_p`` and
    ``jPa[j] = P_R axis_j``: the child pose in the parent frame is
    ``(P_R + sin q P_R K + (1 − cos q) P_R K², P_p)`` (revolute) or
    ``(P_R, P_p + q P_R axis)`` (prismatic). ``A`` (3, 4): work buffer for that pose.
    """
    nj = jpar.shape[0]
    nb = com_local.shape[0]
    off = 6 if floating else 0
    qoff = 7 if floating else 0
    if floating:
        _base_rotation(q, R)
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
        if rev:  # A = C0 + sin q C1 + (1 − cos q) C2, t = P_p
            sq = np.sin(qj)
            vq = 1.0 - np.cos(qj)
            for r in range(3):
                for c in range(3):
                    A[r, c] = jC[j, 0, r, c] + sq * jC[j, 1, r, c] + vq * jC[j, 2, r, c]
                A[r, 3] = jp[j, r]
        else:  # A = C0, t = P_p + q P_R axis
            for r in range(3):
                for c in range(3):
                    A[r, c] = jC[j, 0, r, c]
                A[r, 3] = jp[j, r] + qj * jPa[j, r]
        for r in range(3):
            x0, x1, x2 = R[par, r, 0], R[par, r, 1], R[par, r, 2]
            for c in range(3):
                R[b, r, c] = x0 * A[0, c] + x1 * A[1, c] + x2 * A[2, c]
            p[b, r] = p[par, r] + x0 * A[0, 3] + x1 * A[1, 3] + x2 * A[2, 3]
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


@njit(cache=True, nogil=True, fastmath=_FAST)
def _world_inertia(R, b, inertia, out):
    """``out = R_b I_b R_bᵀ`` (3 x 3), no temporaries (called once per body and state)."""
    for r in range(3):
        x0, x1, x2 = R[b, r, 0], R[b, r, 1], R[b, r, 2]
        t0 = x0 * inertia[b, 0, 0] + x1 * inertia[b, 1, 0] + x2 * inertia[b, 2, 0]
        t1 = x0 * inertia[b, 0, 1] + x1 * inertia[b, 1, 1] + x2 * inertia[b, 2, 1]
        t2 = x0 * inertia[b, 0, 2] + x1 * inertia[b, 1, 2] + x2 * inertia[b, 2, 2]
        for c in range(3):
            out[r, c] = t0 * R[b, c, 0] + t1 * R[b, c, 1] + t2 * R[b, c, 2]


@njit(cache=True, nogil=True, fastmath=_FAST)
def _twists(z, o, col_rev, S):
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


@njit(cache=True, nogil=True, fastmath=_FAST)
def _columns(b, sup, nsup, col_rev, z, o, com, J):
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


@njit(cache=True, nogil=True, fastmath=_FAST)
def _mass_rows(b, ns, sup, m, Iw, J, FT, row, D):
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


@njit(cache=True, nogil=True, fastmath=_FAST)
def _rates(vs, nb, nv, sup, nsup, col_body, Jall, z, o, com, w, cd, zd, od):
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


@njit(cache=True, nogil=True, fastmath=_FAST)
def mass_matrix_batch(
    q, floating, jpar, jrev, jC, jp, jPa, jaxis, mass, com_local, inertia, sup, nsup, col_rev,
    armature, out,
):
    """``out[s] += D(q_s)`` (B, nv, nv): ``Σ_b Σ_{i,j ∈ support(b)} J_i · (M_b J_j)`` + armature.

    ``out`` must come in zeroed (``np.zeros``: fresh pages are zero for free). Per body
    ``FT = (m J_v, 𝓘 J_ω)ᵀ`` is held transposed, so the row ``J_i · F_{0..i}`` is one
    contiguous (vectorisable) loop; only the lower triangle is summed (supports are
    increasing) and it is mirrored at the end.
    """
    B = q.shape[0]
    nb = com_local.shape[0]
    nv = armature.shape[0]
    smax = sup.shape[1]
    R = np.empty((nb, 3, 3))
    p = np.empty((nb, 3))
    com = np.empty((nb, 3))
    z = np.empty((nv, 3))
    o = np.empty((nv, 3))
    Iw = np.empty((3, 3))
    A = np.empty((3, 4))
    J = np.empty((smax, 6))
    FT = np.empty((6, smax))
    row = np.empty(smax)
    for s in range(B):
        _forward(q[s], floating, jpar, jrev, jC, jp, jPa, jaxis, com_local, A, R, p, com, z, o)
        D = out[s]
        for b in range(nb):
            ns = nsup[b]
            if ns == 0:
                continue
            m = mass[b]
            _world_inertia(R, b, inertia, Iw)
            _columns(b, sup, nsup, col_rev, z, o, com, J)
            _mass_rows(b, ns, sup, m, Iw, J, FT, row, D)
        for r in range(nv):
            D[r, r] += armature[r]
            for c in range(r):
                D[c, r] = D[r, c]


@njit(cache=True, nogil=True, fastmath=_FAST)
def bias_batch(
    q, v, a, use_v, use_a, gravity, floating, jpar, jrev, jC, jp, jPa, jaxis, mass, com_local,
    inertia, sup, nsup, col_rev, col_body, armature, out,
):
    """``out[s] = C q̇ + g (+ D q̈)`` (B, nv) by ``Σ_b J_bᵀ F_b`` (module docstring).

    ``use_v = False`` drops every velocity term (then ``out`` is g, or ``D q̈ + g``);
    ``use_a = False`` drops ``D q̈``; ``gravity`` is the gravity vector (zeros for
    ``C q̇`` alone).
    """
    B = q.shape[0]
    nb = com_local.shape[0]
    nv = armature.shape[0]
    smax = sup.shape[1]
    R = np.empty((nb, 3, 3))
    p = np.empty((nb, 3))
    com = np.empty((nb, 3))
    z = np.empty((nv, 3))
    o = np.empty((nv, 3))
    zd = np.zeros((nv, 3))
    od = np.zeros((nv, 3))
    w = np.zeros((nb, 3))
    cd = np.zeros((nb, 3))
    Jall = np.empty((nb, smax, 6))
    Iw = np.empty((3, 3))
    A = np.empty((3, 4))
    acc = np.empty(6)
    F = np.empty(6)
    Iww = np.empty(3)
    for s in range(B):
        qs = q[s]
        vs = v[s] if use_v else v[0]
        as_ = a[s] if use_a else a[0]
        tau = out[s]
        _forward(qs, floating, jpar, jrev, jC, jp, jPa, jaxis, com_local, A, R, p, com, z, o)
        for b in range(nb):
            _columns(b, sup, nsup, col_rev, z, o, com, Jall[b])
        if use_v:
            _rates(vs, nb, nv, sup, nsup, col_body, Jall, z, o, com, w, cd, zd, od)
        for k in range(nv):
            tau[k] = armature[k] * as_[k] if use_a else 0.0
        for b in range(nb):
            ns = nsup[b]
            if ns == 0:
                continue
            J = Jall[b]
            for c in range(6):
                acc[c] = 0.0
            if use_v:  # J̇ q̇ from the column rates
                for i in range(ns):
                    k = sup[b, i]
                    vk = vs[k]
                    if col_rev[k]:
                        d0 = com[b, 0] - o[k, 0]
                        d1 = com[b, 1] - o[k, 1]
                        d2 = com[b, 2] - o[k, 2]
                        e0 = cd[b, 0] - od[k, 0]
                        e1 = cd[b, 1] - od[k, 1]
                        e2 = cd[b, 2] - od[k, 2]
                        acc[0] += (zd[k, 1] * d2 - zd[k, 2] * d1 + z[k, 1] * e2 - z[k, 2] * e1) * vk
                        acc[1] += (zd[k, 2] * d0 - zd[k, 0] * d2 + z[k, 2] * e0 - z[k, 0] * e2) * vk
                        acc[2] += (zd[k, 0] * d1 - zd[k, 1] * d0 + z[k, 0] * e1 - z[k, 1] * e0) * vk
                        acc[3] += zd[k, 0] * vk
                        acc[4] += zd[k, 1] * vk
                        acc[5] += zd[k, 2] * vk
                    else:
                        acc[0] += zd[k, 0] * vk
                        acc[1] += zd[k, 1] * vk
                        acc[2] += zd[k, 2] * vk
            if use_a:  # J q̈
                for i in range(ns):
                    ak = as_[sup[b, i]]
                    for c in range(6):
                        acc[c] += J[i, c] * ak
            m = mass[b]
            _world_inertia(R, b, inertia, Iw)
            for c in range(3):
                F[c] = m * (acc[c] - gravity[c])
            for r in range(3):
                F[3 + r] = Iw[r, 0] * acc[3] + Iw[r, 1] * acc[4] + Iw[r, 2] * acc[5]
            if use_v:
                for r in range(3):
                    Iww[r] = Iw[r, 0] * w[b, 0] + Iw[r, 1] * w[b, 1] + Iw[r, 2] * w[b, 2]
                F[3] += w[b, 1] * Iww[2] - w[b, 2] * Iww[1]
                F[4] += w[b, 2] * Iww[0] - w[b, 0] * Iww[2]
                F[5] += w[b, 0] * Iww[1] - w[b, 1] * Iww[0]
            for i in range(ns):
                t = 0.0
                for c in range(6):
                    t += J[i, c] * F[c]
                tau[sup[b, i]] += t
