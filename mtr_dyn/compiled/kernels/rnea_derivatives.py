"""Live: the compiled per-state loop of :mod:`mtr_dyn.dynamics.rnea_derivatives` (numba).

The same mathematics as that module's docstring (the one rigid-motion rule applied
to the twists ``S_k``, the body twists and accelerations, the spatial inertias about
the world origin), written as scalar loops over one state at a time so that no
numpy call is paid per body or per (body, column) pair. Forward kinematics is
:func:`mtr_dyn.compiled.kernels.common.forward`. 1-dof joints and a floating base; a robot
with ball joints takes the numpy path (as every kernel of the package).

Imported lazily, only when numba is installed (extra ``fast``); ``cache=True``
compiles once per installation. Strict IEEE arithmetic (see ``kernels.common.FAST``).
Array arguments must be C-contiguous float64 / int64.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from mtr_dyn.compiled.kernels.common import FAST, forward, twists, world_inertia


@njit(cache=True, nogil=True, fastmath=FAST)
def _mcross(m, s, out):
    """``out = m × s`` on twists (ω, v)."""
    out[0] = m[1] * s[2] - m[2] * s[1]
    out[1] = m[2] * s[0] - m[0] * s[2]
    out[2] = m[0] * s[1] - m[1] * s[0]
    out[3] = m[1] * s[5] - m[2] * s[4] + m[4] * s[2] - m[5] * s[1]
    out[4] = m[2] * s[3] - m[0] * s[5] + m[5] * s[0] - m[3] * s[2]
    out[5] = m[0] * s[4] - m[1] * s[3] + m[3] * s[1] - m[4] * s[0]


@njit(cache=True, nogil=True, fastmath=FAST)
def _fcross_add(m, f, out):
    """``out += m ×* f`` of a twist (ω, v) on a wrench (n, f)."""
    out[0] += m[1] * f[2] - m[2] * f[1] + m[4] * f[5] - m[5] * f[4]
    out[1] += m[2] * f[0] - m[0] * f[2] + m[5] * f[3] - m[3] * f[5]
    out[2] += m[0] * f[1] - m[1] * f[0] + m[3] * f[4] - m[4] * f[3]
    out[3] += m[1] * f[5] - m[2] * f[4]
    out[4] += m[2] * f[3] - m[0] * f[5]
    out[5] += m[0] * f[4] - m[1] * f[3]


@njit(cache=True, nogil=True, fastmath=FAST)
def _inertia_apply(Ic, c, m, x, out):
    """``out = I x``: ``(𝓘_c ω + c × h, h)`` with ``h = m (v + ω × c)`` (about the origin)."""
    h0 = m * (x[3] + x[1] * c[2] - x[2] * c[1])
    h1 = m * (x[4] + x[2] * c[0] - x[0] * c[2])
    h2 = m * (x[5] + x[0] * c[1] - x[1] * c[0])
    for r in range(3):
        out[r] = Ic[r, 0] * x[0] + Ic[r, 1] * x[1] + Ic[r, 2] * x[2]
    out[0] += c[1] * h2 - c[2] * h1
    out[1] += c[2] * h0 - c[0] * h2
    out[2] += c[0] * h1 - c[1] * h0
    out[3] = h0
    out[4] = h1
    out[5] = h2


@njit(cache=True, nogil=True, fastmath=FAST)
def rnea_derivatives_batch(
    q, v, a, Ag, floating, jpar, jrev, jC, jp, jPa, jaxis, mass, com_local, inertia,
    parent, carrier, before, sup, nsup, col_rev, dq_out, dv_out,
):  # fmt: skip
    """``dq_out[s] = ∂τ/∂q``, ``dv_out[s] = ∂τ/∂q̇`` (B, nv, nv) (module docstring).

    ``before[k] = -1`` (the world) is stored at index nb of the work arrays.
    """
    B = q.shape[0]
    nb = com_local.shape[0]
    nv = col_rev.shape[0]
    off = 6 if floating else 0
    R = np.empty((nb, 3, 3))
    p = np.empty((nb, 3))
    com = np.empty((nb, 3))
    z = np.empty((nv, 3))
    o = np.empty((nv, 3))
    S = np.empty((nv, 6))
    Ic = np.empty((nb, 3, 3))
    V = np.zeros((nb + 1, 6))
    A = np.zeros((nb + 1, 6))
    h = np.empty((nb, 6))
    F = np.empty((nb, 6))
    dFq = np.empty((nb, nv, 6))
    dFv = np.empty((nb, nv, 6))
    t1 = np.empty(6)
    t2 = np.empty(6)
    t3 = np.empty(6)
    W = np.empty(6)
    X = np.empty(6)
    df = np.empty(6)
    IA = np.empty((nb, 6))
    P1 = np.empty((nv, 6))
    P2 = np.empty((nv, 6))
    P4 = np.empty((nv, 6))
    for s in range(B):
        qs, vs, as_ = q[s], v[s], a[s]
        forward(qs, floating, jpar, jrev, jC, jp, jPa, jaxis, com_local, R, p, com, z, o)
        twists(z, o, col_rev, S)
        for c in range(6):
            V[nb, c] = 0.0
            A[nb, c] = Ag[c]
        # Forward pass: V_b, A_b, momenta h_b and wrenches f_b (into F).
        for b in range(nb):
            world_inertia(R, b, inertia, Ic[b])
            par = parent[b] if parent[b] >= 0 else nb
            for c in range(6):
                V[b, c] = V[par, c]
                A[b, c] = A[par, c]
            # The columns body b's joint adds: the base block, or 1-dof column off + b − 1.
            k0 = 0 if b == 0 else off + b - 1
            k1 = off if b == 0 else k0 + 1
            for k in range(k0, k1):
                for c in range(6):
                    V[b, c] += S[k, c] * vs[k]
            for k in range(k0, k1):
                _mcross(V[b], S[k], t1)
                for c in range(6):
                    A[b, c] += S[k, c] * as_[k] + t1[c] * vs[k]
            _inertia_apply(Ic[b], com[b], mass[b], V[b], h[b])
            _inertia_apply(Ic[b], com[b], mass[b], A[b], IA[b])
            for c in range(6):
                F[b, c] = IA[b, c]
            _fcross_add(V[b], h[b], F[b])
        for b in range(nb - 1, 0, -1):
            for c in range(6):
                F[parent[b], c] += F[b, c]
        for b in range(nb):
            for l in range(nv):
                for c in range(6):
                    dFq[b, l, c] = 0.0
                    dFv[b, l, c] = 0.0
        # Per column l: P1 = S_l × A_λ, P2 = V_λ × S_l, P4 = V_βl × S_l (λ, β of l).
        for l in range(nv):
            lam = before[l] if before[l] >= 0 else nb
            _mcross(S[l], A[lam], P1[l])
            _mcross(V[lam], S[l], P2[l])
            _mcross(V[carrier[l]], S[l], P4[l])
        # Every (body b, column l in supp b): ∂f_b along q_l and q̇_l. The module
        # docstring's ∂f = dI A + I dA + dV ×* h + V ×* (dI V + I dV), with
        # dI x = S_l ×* (I x) − I (S_l × x) and V − W = V_λ, collects into
        #   ∂f/∂q_l = S_l ×* (I A) + I (P2 × W − P1) + (S_l × W) ×* h + V ×* (S_l ×* h + I P2),
        #   ∂f/∂q̇_l = I (P4 + S_l × W) + S_l ×* h + V ×* (I S_l):
        # four inertia products per pair instead of seven.
        for b in range(nb):
            Ib, cb, mb, hb, Vb = Ic[b], com[b], mass[b], h[b], V[b]
            for i in range(nsup[b]):
                l = sup[b, i]
                lam = before[l] if before[l] >= 0 else nb
                Sl = S[l]
                for c in range(6):
                    W[c] = Vb[c] - V[lam, c]
                _mcross(Sl, W, X)  # S_l × W
                _mcross(P2[l], W, t1)
                for c in range(6):
                    t1[c] -= P1[l, c]
                _inertia_apply(Ib, cb, mb, t1, df)  # I (P2 × W − P1)
                _fcross_add(Sl, IA[b], df)
                _fcross_add(X, hb, df)
                for c in range(6):
                    t2[c] = 0.0
                _fcross_add(Sl, hb, t2)  # S_l ×* h, used twice
                _inertia_apply(Ib, cb, mb, P2[l], t3)
                for c in range(6):
                    t3[c] += t2[c]
                _fcross_add(Vb, t3, df)
                for c in range(6):
                    dFq[b, l, c] = df[c]
                for c in range(6):
                    t1[c] = P4[l, c] + X[c]
                _inertia_apply(Ib, cb, mb, t1, df)
                for c in range(6):
                    df[c] += t2[c]
                _inertia_apply(Ib, cb, mb, Sl, t3)
                _fcross_add(Vb, t3, df)
                for c in range(6):
                    dFv[b, l, c] = df[c]
        for b in range(nb - 1, 0, -1):
            pb = parent[b]
            for l in range(nv):
                for c in range(6):
                    dFq[pb, l, c] += dFq[b, l, c]
                    dFv[pb, l, c] += dFv[b, l, c]
        dq, dv = dq_out[s], dv_out[s]
        for k in range(nv):
            ck = carrier[k]
            for l in range(nv):
                x = 0.0
                y = 0.0
                for c in range(6):
                    x += S[k, c] * dFq[ck, l, c]
                    y += S[k, c] * dFv[ck, l, c]
                dq[k, l] = x
                dv[k, l] = y
            # (S_l × S_k)ᵀ F_βk for every column l in supp β_k (axis k beyond l).
            for i in range(nsup[ck]):
                l = sup[ck, i]
                _mcross(S[l], S[k], t1)
                x = 0.0
                for c in range(6):
                    x += t1[c] * F[ck, c]
                dq[k, l] += x
