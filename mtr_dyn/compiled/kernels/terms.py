"""Live: compiled evaluation of every term at once (numba): one forward kinematics per state.

Imported lazily by :mod:`mtr_dyn.dynamics.terms`, only when numba is installed. Per state the
kernel runs :func:`mtr_dyn.compiled.kernels.common.forward` once, builds each body's com
Jacobian columns over its support once (``columns``), and derives from them (the
formulas of :mod:`mtr_dyn.dynamics.fast.dispatch`, its docstring has the derivations):

* ``D = Σ_b J_bᵀ M_b J_b + diag(armature)`` (lower triangle, mirrored);
* ``g = −Σ_b m_b J_vbᵀ g_world``;
* ``C q̇ = Σ_b J_vbᵀ m_b J̇_vb q̇ + J_ωbᵀ (𝓘_b J̇_ωb q̇ + ω_b × 𝓘_b ω_b)`` from the
  exact column rates ``ż_k = ω_β × z_k``, ``ȯ_k = ċ_β + ω_β × (o_k − c_β)``;
* ``τ = D a + C q̇ + g`` (D is at hand, so ``D a`` is the product, not a second sum
  over bodies), ``K = ½ q̇ᵀ D q̇``, ``P = −Σ_b m_b gᵀ c_b`` over the moving bodies;
* the Jacobian of each listed link frame (a point fixed on a body): the same columns
  at the point instead of the com.

Strict IEEE arithmetic, ``cache=True``, ``nogil=True`` (the batch may be split over
threads: each state is computed on its own, so the split never changes a bit).
1-dof joints only, like the other kernels (a ball joint takes the numpy path).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from mtr_dyn.compiled.kernels.common import (
    FAST,
    columns,
    forward,
    mass_rows,
    rates,
    world_inertia,
)


@njit(cache=True, nogil=True, fastmath=FAST)
def _coriolis_body(b, ns, sup, col_rev, vs, m, Iw, J, z, o, com, w, cd, zd, od, acc, F, cq):
    """``C q̇ += J_bᵀ (m J̇_v q̇, 𝓘 J̇_ω q̇ + ω × 𝓘 ω)`` for body b."""
    for c in range(6):
        acc[c] = 0.0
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
    w0, w1, w2 = w[b, 0], w[b, 1], w[b, 2]
    i0 = Iw[0, 0] * w0 + Iw[0, 1] * w1 + Iw[0, 2] * w2
    i1 = Iw[1, 0] * w0 + Iw[1, 1] * w1 + Iw[1, 2] * w2
    i2 = Iw[2, 0] * w0 + Iw[2, 1] * w1 + Iw[2, 2] * w2
    for c in range(3):
        F[c] = m * acc[c]
        F[3 + c] = Iw[c, 0] * acc[3] + Iw[c, 1] * acc[4] + Iw[c, 2] * acc[5]
    F[3] += w1 * i2 - w2 * i1
    F[4] += w2 * i0 - w0 * i2
    F[5] += w0 * i1 - w1 * i0
    for i in range(ns):
        t = 0.0
        for c in range(6):
            t += J[i, c] * F[c]
        cq[sup[b, i]] += t


@njit(cache=True, nogil=True, fastmath=FAST)
def terms_batch(
    q, v, a, use_a, gravity, floating, jpar, jrev, jC, jp, jPa, jaxis, mass, com_local,
    inertia, sup, nsup, col_rev, col_body, armature, first_moving, link_body, link_point,
    D_out, g_out, c_out, tau_out, J_out, K_out, P_out,
):
    """Every term of states ``q[s], v[s]`` (and ``a[s]`` when ``use_a``), one
    kinematics per state (module docstring).

    Outputs (B rows each): ``D_out`` (nv, nv), ``g_out``, ``c_out`` (C q̇), ``tau_out``
    (nv,; untouched unless ``use_a``), ``J_out`` (6 L, nv) zeroed on entry (the rows
    ``6 l .. 6 l + 5`` of link l: linear then angular, world axes, at the point
    ``p_b + R_b link_point[l]`` of body ``link_body[l]``), ``K_out``, ``P_out`` (B,).
    ``first_moving``: 1 for a fixed base (the root body adds no potential energy).
    """
    B = q.shape[0]
    nb = com_local.shape[0]
    nv = armature.shape[0]
    smax = sup.shape[1]
    nl = link_body.shape[0]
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
    Iwall = np.empty((nb, 3, 3))
    FT = np.empty((6, smax))
    row = np.empty(smax)
    acc = np.empty(6)
    F = np.empty(6)
    pts = np.empty((nb, 3))  # row b: the link point of body b being evaluated
    Jl = np.empty((smax, 6))
    for s in range(B):
        qs = q[s]
        vs = v[s]
        forward(qs, floating, jpar, jrev, jC, jp, jPa, jaxis, com_local, R, p, com, z, o)
        D = D_out[s]
        g = g_out[s]
        cq = c_out[s]
        for k in range(nv):
            D[k, k] = 0.0
            for c in range(k):
                D[k, c] = 0.0
            g[k] = 0.0
            cq[k] = 0.0
        for b in range(nb):
            columns(b, sup, nsup, col_rev, z, o, com, Jall[b])
            world_inertia(R, b, inertia, Iwall[b])
        rates(vs, nb, nv, sup, nsup, col_body, Jall, z, o, com, w, cd, zd, od)
        P = 0.0
        for b in range(nb):
            m = mass[b]
            if b >= first_moving:
                h = gravity[0] * com[b, 0] + gravity[1] * com[b, 1] + gravity[2] * com[b, 2]
                P -= m * h
            ns = nsup[b]
            if ns == 0:
                continue
            J = Jall[b]
            mass_rows(b, ns, sup, m, Iwall[b], J, FT, row, D)
            for i in range(ns):
                gi = J[i, 0] * gravity[0] + J[i, 1] * gravity[1] + J[i, 2] * gravity[2]
                g[sup[b, i]] -= m * gi
            _coriolis_body(
                b, ns, sup, col_rev, vs, m, Iwall[b], J, z, o, com, w, cd, zd, od, acc, F, cq
            )
        P_out[s] = P
        K = 0.0
        for r in range(nv):
            D[r, r] += armature[r]
            for c in range(r):
                D[c, r] = D[r, c]
        for r in range(nv):
            t = 0.0
            for c in range(nv):
                t += D[r, c] * vs[c]
            K += vs[r] * t
        K_out[s] = 0.5 * K
        if use_a:
            as_ = a[s]
            tau = tau_out[s]
            for r in range(nv):
                t = 0.0
                for c in range(nv):
                    t += D[r, c] * as_[c]
                tau[r] = t + cq[r] + g[r]
        Js = J_out[s]
        for li in range(nl):
            b = link_body[li]
            for r in range(3):
                pts[b, r] = (
                    p[b, r]
                    + R[b, r, 0] * link_point[li, 0]
                    + R[b, r, 1] * link_point[li, 1]
                    + R[b, r, 2] * link_point[li, 2]
                )
            columns(b, sup, nsup, col_rev, z, o, pts, Jl)  # body b's columns at the point
            for i in range(nsup[b]):
                k = sup[b, i]
                for c in range(6):
                    Js[6 * li + c, k] = Jl[i, c]
