"""Reference: the literal per-body sums D = Σ_b J_bᵀ M_b J_b and Σ_b J_bᵀ F_b, compiled (numba).

Reference, not a live path: ``mass_matrix_chunk(..., literal=True)`` of
:mod:`mtr_dyn.dynamics.fast.dispatch` and the tests call it to hold the live kernels
(composite bodies for D, Newton-Euler for the bias) to the lecture's sum term by term.
Imported lazily, only when numba is installed (extra ``fast``). The mathematics is that of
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
the velocity terms switched off); their helpers (forward kinematics with the one
joint-pose step, com Jacobian columns, world inertias, D rows, column rates) are the
shared ones of :mod:`mtr_dyn.compiled.kernels.common`, all ``cache=True`` so that the
machine code is compiled once per installation (and again when this file
changes). Single-threaded: one state after another, like a Python loop over
Pinocchio calls.

Array arguments must be C-contiguous float64 / int64 (the caller makes them so);
every other layout would compile a second specialisation.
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
    J = np.empty((smax, 6))
    FT = np.empty((6, smax))
    row = np.empty(smax)
    for s in range(B):
        forward(q[s], floating, jpar, jrev, jC, jp, jPa, jaxis, com_local, R, p, com, z, o)
        D = out[s]
        for b in range(nb):
            ns = nsup[b]
            if ns == 0:
                continue
            m = mass[b]
            world_inertia(R, b, inertia, Iw)
            columns(b, sup, nsup, col_rev, z, o, com, J)
            mass_rows(b, ns, sup, m, Iw, J, FT, row, D)
        for r in range(nv):
            D[r, r] += armature[r]
            for c in range(r):
                D[c, r] = D[r, c]


@njit(cache=True, nogil=True, fastmath=FAST)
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
    acc = np.empty(6)
    F = np.empty(6)
    Iww = np.empty(3)
    for s in range(B):
        qs = q[s]
        vs = v[s] if use_v else v[0]
        as_ = a[s] if use_a else a[0]
        tau = out[s]
        forward(qs, floating, jpar, jrev, jC, jp, jPa, jaxis, com_local, R, p, com, z, o)
        for b in range(nb):
            columns(b, sup, nsup, col_rev, z, o, com, Jall[b])
        if use_v:
            rates(vs, nb, nv, sup, nsup, col_body, Jall, z, o, com, w, cd, zd, od)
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
            world_inertia(R, b, inertia, Iw)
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
