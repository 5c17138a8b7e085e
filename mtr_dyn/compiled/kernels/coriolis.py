"""Live: compiled Christoffel ``C(q, q̇)`` of one state (numba), without the (n, n, n) tensor.

:func:`mtr_dyn.dynamics.euler_lagrange.coriolis_matrix` contracts the exact ``∂D/∂q_k`` with q̇:
``C_kj = ½ Σ_i q̇_i (∂_i d_kj + ∂_j d_ki − ∂_k d_ij)``. With ``N_jk = ∂_k (D q̇)_j``
(q̇ held fixed) the three sums are ``Ḋ_kj``, ``N_kj`` and, D being symmetric,
``Σ_i q̇_i ∂_k d_ij = N_jk``, so

    ``C = ½ (Ḋ + N − Nᵀ)``,

the same matrix (not another factorisation of the bias). Per body b, with its com
Jacobian columns ``J_i = (J_vi, J_ωi)`` over its support (base columns first),
``F_i = (m J_vi, 𝓘 J_ωi)``, ``V = J q̇ = (ċ, ω)`` and ``MV = (m ċ, 𝓘 ω)``, and the
column derivatives of :mod:`mtr_dyn.dynamics.euler_lagrange` along joint directions a,

    ``∂_a J_i = (z_a × J_vi, z_a × J_ωi)`` (a revolute, a ≤ i),
    ``(z_i × J_va, 0)`` (i revolute, i < a), else 0; ``∂_a 𝓘 = [z_a]× 𝓘 − 𝓘 [z_a]×``,

both contractions need only sums along the support (prefix and suffix sums, so the
work per body is that of D):

* ``Y_i = Σ_a q̇_a ∂_a J_i = (ζ_i × J_vi + z_i × σ_i, ζ_i × J_ωi)`` with
  ``ζ_i = Σ_{a ≤ i, revolute joint} q̇_a z_a`` and ``σ_i = Σ_{joint a > i} q̇_a J_va``
  (the second term for revolute i only); then
  ``Ḋ_ij = Y_i · F_j + F_i · Y_j + J_ωi · (∂𝓘 J_ωj)`` with ``∂𝓘 = [ζ]× 𝓘 − 𝓘 [ζ]×``,
  ζ over the whole support;
* ``W_a = Σ_i q̇_i ∂_a J_i = (z_a × T_va + ρ_a × J_va, z_a × T_ωa)`` with
  ``T_a = Σ_{i ≥ a} q̇_i J_i`` (the z_a terms for revolute a only) and
  ``ρ_a = Σ_{i < a, revolute} q̇_i z_i``; then
  ``N_ja = ∂_a J_j · MV + F_j · W_a + J_ωj · (∂_a 𝓘 ω)``, where
  ``∂_a J_j · MV = z_a · (J_vj × m ċ + J_ωj × 𝓘 ω)`` (a revolute, a ≤ j) or
  ``z_j · (J_va × m ċ)`` (j revolute, j < a) by the triple product.

Derivative directions are joint columns only: along the base directions D is
invariant (:mod:`mtr_dyn.dynamics.euler_lagrange`), so N has zero base columns and Ḋ no base
terms. For a floating base the Boltzmann-Hamel block ``H(p_b)``,
``p_b = (D q̇)_base = Σ_b (J_bᵀ MV_b)_base + armature q̇``, is subtracted as in
:func:`mtr_dyn.dynamics.euler_lagrange.hamel`. Ball joints are not handled here (their robots take
the numpy path). Strict IEEE; a status as in :mod:`mtr_dyn.compiled.kernels.single`.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from mtr_dyn.compiled.kernels.common import FAST, columns, forward, world_inertia
from mtr_dyn.compiled.kernels.single import (
    ST_BAD_INPUT,
    ST_NOT_FINITE,
    ST_OK,
    finite,
    finite2,
    model,
    state,
)


@njit(cache=True, nogil=True, fastmath=FAST)
def _cross(a0, a1, a2, b0, b1, b2):
    return a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0


@njit(cache=True, nogil=True, fastmath=FAST)
def _body_terms(b, v, m, Iw, J, sup, ns, off, col_rev, z, Dd, N, Dv, F, Y, S, T, Zp, Rp, H):
    """Body b's share of ``Ḋ`` (lower triangle), ``N`` and ``D q̇`` (module docstring)."""
    V = np.zeros(6)
    for i in range(ns):
        vk = v[sup[b, i]]
        for c in range(6):
            V[c] += J[i, c] * vk
    mc0, mc1, mc2 = m * V[0], m * V[1], m * V[2]
    Iw0 = Iw[0, 0] * V[3] + Iw[0, 1] * V[4] + Iw[0, 2] * V[5]
    Iw1 = Iw[1, 0] * V[3] + Iw[1, 1] * V[4] + Iw[1, 2] * V[5]
    Iw2 = Iw[2, 0] * V[3] + Iw[2, 1] * V[4] + Iw[2, 2] * V[5]
    for i in range(ns):
        for c in range(3):
            F[i, c] = m * J[i, c]
            F[i, 3 + c] = Iw[c, 0] * J[i, 3] + Iw[c, 1] * J[i, 4] + Iw[c, 2] * J[i, 5]
        Dv[sup[b, i]] += (J[i, 0] * mc0 + J[i, 1] * mc1 + J[i, 2] * mc2
                          + J[i, 3] * Iw0 + J[i, 4] * Iw1 + J[i, 5] * Iw2)  # fmt: skip
    # Prefix sums ζ_i (revolute joints a ≤ i) and ρ_i (revolute i' < i, base included).
    ze = np.zeros(3)
    rh = np.zeros(3)
    for i in range(ns):
        k = sup[b, i]
        vk = v[k]
        for c in range(3):
            Rp[i, c] = rh[c]
        if col_rev[k]:
            for c in range(3):
                rh[c] += vk * z[k, c]
                if k >= off:
                    ze[c] += vk * z[k, c]
        for c in range(3):
            Zp[i, c] = ze[c]
    # Suffix sums σ_i (joints a > i, q̇_a J_va) and T_i (all i' ≥ i, q̇ J).
    sg = np.zeros(3)
    tt = np.zeros(6)
    for i in range(ns - 1, -1, -1):
        k = sup[b, i]
        vk = v[k]
        for c in range(3):
            S[i, c] = sg[c]
        for c in range(6):
            tt[c] += vk * J[i, c]
            T[i, c] = tt[c]
        if k >= off:
            for c in range(3):
                sg[c] += vk * J[i, c]
    # Y_i, and H_j = ∂𝓘 J_ωj = ζ × (𝓘 J_ωj) − 𝓘 (ζ × J_ωj).
    for i in range(ns):
        k = sup[b, i]
        a0, a1, a2 = _cross(Zp[i, 0], Zp[i, 1], Zp[i, 2], J[i, 0], J[i, 1], J[i, 2])
        if col_rev[k]:
            e0, e1, e2 = _cross(z[k, 0], z[k, 1], z[k, 2], S[i, 0], S[i, 1], S[i, 2])
            a0, a1, a2 = a0 + e0, a1 + e1, a2 + e2
        Y[i, 0], Y[i, 1], Y[i, 2] = a0, a1, a2
        Y[i, 3], Y[i, 4], Y[i, 5] = _cross(Zp[i, 0], Zp[i, 1], Zp[i, 2], J[i, 3], J[i, 4], J[i, 5])
    z0, z1, z2 = Zp[ns - 1, 0], Zp[ns - 1, 1], Zp[ns - 1, 2]
    for j in range(ns):
        h0, h1, h2 = _cross(z0, z1, z2, F[j, 3], F[j, 4], F[j, 5])
        u0, u1, u2 = _cross(z0, z1, z2, J[j, 3], J[j, 4], J[j, 5])
        for c in range(3):
            H[j, c] = (h0, h1, h2)[c] - (Iw[c, 0] * u0 + Iw[c, 1] * u1 + Iw[c, 2] * u2)
    for i in range(ns):
        Dr = Dd[sup[b, i]]
        for j in range(i + 1):
            t = 0.0
            for c in range(6):
                t += Y[i, c] * F[j, c] + F[i, c] * Y[j, c]
            t += J[i, 3] * H[j, 0] + J[i, 4] * H[j, 1] + J[i, 5] * H[j, 2]
            Dr[sup[b, j]] += t
    # N_ja for joint directions a.
    for a in range(ns):
        ka = sup[b, a]
        if ka < off:
            continue
        rev_a = col_rev[ka] != 0
        za0, za1, za2 = z[ka, 0], z[ka, 1], z[ka, 2]
        w0, w1, w2 = _cross(Rp[a, 0], Rp[a, 1], Rp[a, 2], J[a, 0], J[a, 1], J[a, 2])
        w3 = w4 = w5 = 0.0
        d0 = d1 = d2 = 0.0  # ∂_a 𝓘 ω = z_a × 𝓘ω − 𝓘 (z_a × ω)
        if rev_a:
            e0, e1, e2 = _cross(za0, za1, za2, T[a, 0], T[a, 1], T[a, 2])
            w0, w1, w2 = w0 + e0, w1 + e1, w2 + e2
            w3, w4, w5 = _cross(za0, za1, za2, T[a, 3], T[a, 4], T[a, 5])
            h0, h1, h2 = _cross(za0, za1, za2, Iw0, Iw1, Iw2)
            u0, u1, u2 = _cross(za0, za1, za2, V[3], V[4], V[5])
            d0 = h0 - (Iw[0, 0] * u0 + Iw[0, 1] * u1 + Iw[0, 2] * u2)
            d1 = h1 - (Iw[1, 0] * u0 + Iw[1, 1] * u1 + Iw[1, 2] * u2)
            d2 = h2 - (Iw[2, 0] * u0 + Iw[2, 1] * u1 + Iw[2, 2] * u2)
        q0, q1, q2 = _cross(J[a, 0], J[a, 1], J[a, 2], mc0, mc1, mc2)  # J_va × m ċ
        for j in range(ns):
            kj = sup[b, j]
            t = (F[j, 0] * w0 + F[j, 1] * w1 + F[j, 2] * w2
                 + F[j, 3] * w3 + F[j, 4] * w4 + F[j, 5] * w5
                 + J[j, 3] * d0 + J[j, 4] * d1 + J[j, 5] * d2)  # fmt: skip
            if rev_a and a <= j:
                p0, p1, p2 = _cross(J[j, 0], J[j, 1], J[j, 2], mc0, mc1, mc2)
                r0, r1, r2 = _cross(J[j, 3], J[j, 4], J[j, 5], Iw0, Iw1, Iw2)
                t += za0 * (p0 + r0) + za1 * (p1 + r1) + za2 * (p2 + r2)
            elif j < a and col_rev[kj]:
                t += z[kj, 0] * q0 + z[kj, 1] * q1 + z[kj, 2] * q2
            N[kj, ka] += t


@njit(cache=True, nogil=True, fastmath=FAST)
def coriolis_one(q, v, fb, ib, out):
    """``out = C(q, q̇)`` (nv, nv), Christoffel form minus the Hamel term; a status."""
    qs = np.empty(q.shape[0])
    if not state(q, fb, ib, qs) or not finite(v):
        return ST_BAD_INPUT
    jC, jp, jPa, jaxis, mass, com_local, inertia, armature, _, jpar, jrev, sup, nsup, col_rev, \
        _ = model(fb, ib)  # fmt: skip
    floating = ib[0] != 0
    nb, nv, smax = ib[2], ib[3], ib[5]
    off = 6 if floating else 0
    R = np.empty((nb, 3, 3))
    p = np.empty((nb, 3))
    com = np.empty((nb, 3))
    z = np.empty((nv, 3))
    o = np.empty((nv, 3))
    forward(qs, floating, jpar, jrev, jC, jp, jPa, jaxis, com_local, R, p, com, z, o)
    Iw = np.empty((3, 3))
    J = np.empty((smax, 6))
    F = np.empty((smax, 6))
    Y = np.empty((smax, 6))
    T = np.empty((smax, 6))
    S = np.empty((smax, 3))
    Zp = np.empty((smax, 3))
    Rp = np.empty((smax, 3))
    H = np.empty((smax, 3))
    Dd = np.zeros((nv, nv))
    N = np.zeros((nv, nv))
    Dv = np.zeros(nv)
    for b in range(nb):
        ns = nsup[b]
        if ns == 0:
            continue
        world_inertia(R, b, inertia, Iw)
        columns(b, sup, nsup, col_rev, z, o, com, J)
        _body_terms(b, v, mass[b], Iw, J, sup, ns, off, col_rev, z, Dd, N, Dv, F, Y, S, T,
                    Zp, Rp, H)  # fmt: skip
    for r in range(nv):
        for c in range(r):
            Dd[c, r] = Dd[r, c]
    for r in range(nv):
        for c in range(nv):
            out[r, c] = 0.5 * (Dd[r, c] + N[r, c] - N[c, r])
    if floating:  # C −= H(p_b): [[0, [p_lin]×], [[p_lin]×, [p_ang]×]]
        pb = np.empty(6)
        for c in range(6):
            pb[c] = Dv[c] + armature[c] * v[c]
        for t in range(2):
            for blk in range(2):
                if t == 0 and blk == 0:
                    continue
                s = 3 if t == 1 and blk == 1 else 0  # p_ang for the (ω, ω) block
                x0, x1, x2 = pb[s], pb[s + 1], pb[s + 2]
                r0, c0 = 3 * t, 3 * blk
                out[r0 + 0, c0 + 1] += x2
                out[r0 + 0, c0 + 2] -= x1
                out[r0 + 1, c0 + 0] -= x2
                out[r0 + 1, c0 + 2] += x0
                out[r0 + 2, c0 + 0] += x1
                out[r0 + 2, c0 + 1] -= x0
    return ST_OK if finite2(out) else ST_NOT_FINITE


@njit(cache=True, nogil=True, fastmath=FAST)
def coriolis_batch(q, v, fb, ib, out):
    """``out[s] = C(q_s, q̇_s)`` (B, nv, nv) by :func:`coriolis_one` per state; the first
    status that is not OK (the caller then runs its full path for the error it names)."""
    for s in range(q.shape[0]):
        status = coriolis_one(q[s], v[s], fb, ib, out[s])
        if status != ST_OK:
            return status
    return ST_OK
