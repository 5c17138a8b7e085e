"""Live: compiled recursive Newton-Euler (numba): ``τ = D q̈ + C q̇ + g`` in O(n) per state.

The lecture's Newton-Euler recursion of :mod:`mtr_dyn.dynamics.newton_euler` (its docstring
has the formulas), world frame, written as scalar loops so that no numpy call is paid
per joint. Per state:

* forward kinematics fused into the outward pass, in relative vectors only (the
  recursion never needs a position): ``R_c = R_p A_j(q_j)`` with
  ``A_j = P_R (I + sin q K̂ + (1 − cos q) K̂²)`` (revolute) or ``P_R`` (prismatic),
  ``r = p_c − p_p = R_p t_j`` (``t_j = P_p``, or ``P_p + q P_R axis``), the axis
  ``z = R_c axis`` and the com offset ``ρ = c − p_c = R_c c_local``;
* outward pass, body c moved by joint j from parent p, ``r = p_c − p_p``:
  ``a_c = a_p + ω̇_p × r + ω_p × (ω_p × r)`` (a: acceleration of the body origin);
  revolute ``ω_c = ω_p + z q̇``, ``ω̇_c = ω̇_p + z q̈ + (ω_p × z) q̇``; prismatic
  ``ω_c = ω_p``, ``ω̇_c = ω̇_p``, ``a_c += 2 (ω_p × z) q̇ + z q̈``. Gravity enters as
  the root's acceleration ``a_0 = −g`` (a uniform acceleration of every point, so
  ``m (a_com − g)`` of every body comes out of the same recursion);
* inward pass, leaves first: ``ρ = c − p_c``, ``a_com = a_c + ω̇ × ρ + ω × (ω × ρ)``,
  ``F = m a_com``, ``N = R (I ω̇ₗ + ωₗ × I ωₗ)`` with ``ωₗ = Rᵀ ω`` (body frame: the
  constant body inertia, no ``R I Rᵀ`` per state); ``f_c += F``, ``n_c += N + ρ × F``
  (moment about ``p_c``); ``τ_j = z · n_c`` (revolute, ``p_c`` is on the axis) or
  ``z · f_c`` (prismatic), plus ``armature_j q̈_j``; then ``f_p += f_c``,
  ``n_p += n_c + r × f_c``;
* floating base with ``v = (Rᵀ ṗ, ω_b)``: ``ω_0 = R ω_b``, ``ω̇_0 = R ω̇_b``,
  ``a_0 = R (v̇_lin + ω_b × v_lin) − g``; the base rows of τ are ``(Rᵀ f_0, Rᵀ n_0)``.

``use_v = False`` skips the velocity terms (``g`` or ``D q̈ + g``), ``use_a = False``
the acceleration terms (``C q̇ + g``); ``gravity`` zero gives ``C q̇`` alone. 1-dof
joints and a floating base (ball joints take the numpy path). Strict IEEE arithmetic
(no fastmath), as :mod:`mtr_dyn.compiled.kernels.common`: every state gives the same bits,
whatever batch or thread it is computed in. Arrays C-contiguous float64 / int64.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from mtr_dyn.compiled.kernels.common import FAST, base_rotation, joint_pose


@njit(cache=True, nogil=True, fastmath=FAST)
def _rnea_state(
    qs, vs, as_, use_v, use_a, gravity, floating, jpar, jrev, jC, jp, jPa, jaxis, mass,
    com_local, inertia, armature, R, rr, zz, w, wd, al, f, n, tau,
):  # fmt: skip
    """``tau = D q̈ + C q̇ + g`` of one state (module docstring); the rest are work arrays:
    ``R`` (nb, 3, 3) body rotations, ``rr`` (nb, 3) ``p_c − p_p``, ``zz`` (nb, 3) the axis
    of the joint moving each body, ``w``, ``wd``, ``al``, ``f``, ``n`` (nb, 3).

    The kinematics is fused into the outward pass, in relative vectors only
    (``r = R_p t_j``, ``ρ = R_c c_local``): the recursion never needs a position."""
    nb = com_local.shape[0]
    nj = jpar.shape[0]
    off = 6 if floating else 0
    qoff = 7 if floating else 0
    # Root: R_0, ω, ω̇ and the origin's acceleration (gravity as a uniform −g).
    for c in range(3):
        w[0, c] = 0.0
        wd[0, c] = 0.0
        al[0, c] = -gravity[c]
    if floating:
        base_rotation(qs, R)
        R0 = R[0]
        if use_v:
            x0, x1, x2 = vs[0], vs[1], vs[2]
            y0, y1, y2 = vs[3], vs[4], vs[5]
            for c in range(3):
                w[0, c] = R0[c, 0] * y0 + R0[c, 1] * y1 + R0[c, 2] * y2
            u0, u1, u2 = y1 * x2 - y2 * x1, y2 * x0 - y0 * x2, y0 * x1 - y1 * x0
        else:
            u0 = u1 = u2 = 0.0
        if use_a:
            u0 += as_[0]
            u1 += as_[1]
            u2 += as_[2]
            for c in range(3):
                wd[0, c] = R0[c, 0] * as_[3] + R0[c, 1] * as_[4] + R0[c, 2] * as_[5]
        for c in range(3):
            al[0, c] += R0[c, 0] * u0 + R0[c, 1] * u1 + R0[c, 2] * u2
    else:
        for r_ in range(3):
            for c in range(3):
                R[0, r_, c] = 1.0 if r_ == c else 0.0
    # Outward pass: pose, then ω, ω̇ and the origin's acceleration.
    for j in range(nj):
        pb = jpar[j]
        cb = j + 1
        k = off + j
        qj = qs[qoff + j]
        rev = jrev[j] != 0
        Rp = R[pb]
        Rc = R[cb]
        t0, t1, t2 = joint_pose(qj, rev, jC[j], jp[j], jPa[j], Rp, Rc)  # R_c = R_p A, t
        r0 = Rp[0, 0] * t0 + Rp[0, 1] * t1 + Rp[0, 2] * t2  # r = p_c − p_p = R_p t
        r1 = Rp[1, 0] * t0 + Rp[1, 1] * t1 + Rp[1, 2] * t2
        r2 = Rp[2, 0] * t0 + Rp[2, 1] * t1 + Rp[2, 2] * t2
        rr[cb, 0], rr[cb, 1], rr[cb, 2] = r0, r1, r2
        ax0, ax1, ax2 = jaxis[j, 0], jaxis[j, 1], jaxis[j, 2]
        z0 = Rc[0, 0] * ax0 + Rc[0, 1] * ax1 + Rc[0, 2] * ax2
        z1 = Rc[1, 0] * ax0 + Rc[1, 1] * ax1 + Rc[1, 2] * ax2
        z2 = Rc[2, 0] * ax0 + Rc[2, 1] * ax1 + Rc[2, 2] * ax2
        zz[cb, 0], zz[cb, 1], zz[cb, 2] = z0, z1, z2
        wp0, wp1, wp2 = w[pb, 0], w[pb, 1], w[pb, 2]
        dp0, dp1, dp2 = wd[pb, 0], wd[pb, 1], wd[pb, 2]
        e0 = wp1 * r2 - wp2 * r1  # ω_p × r
        e1 = wp2 * r0 - wp0 * r2
        e2 = wp0 * r1 - wp1 * r0
        al[cb, 0] = al[pb, 0] + (dp1 * r2 - dp2 * r1) + (wp1 * e2 - wp2 * e1)
        al[cb, 1] = al[pb, 1] + (dp2 * r0 - dp0 * r2) + (wp2 * e0 - wp0 * e2)
        al[cb, 2] = al[pb, 2] + (dp0 * r1 - dp1 * r0) + (wp0 * e1 - wp1 * e0)
        qd = vs[k] if use_v else 0.0
        qdd = as_[k] if use_a else 0.0
        c0 = (wp1 * z2 - wp2 * z1) * qd  # (ω_p × z) q̇
        c1 = (wp2 * z0 - wp0 * z2) * qd
        c2 = (wp0 * z1 - wp1 * z0) * qd
        if rev:
            w[cb, 0] = wp0 + z0 * qd
            w[cb, 1] = wp1 + z1 * qd
            w[cb, 2] = wp2 + z2 * qd
            wd[cb, 0] = dp0 + z0 * qdd + c0
            wd[cb, 1] = dp1 + z1 * qdd + c1
            wd[cb, 2] = dp2 + z2 * qdd + c2
        else:
            w[cb, 0], w[cb, 1], w[cb, 2] = wp0, wp1, wp2
            wd[cb, 0], wd[cb, 1], wd[cb, 2] = dp0, dp1, dp2
            al[cb, 0] += 2.0 * c0 + z0 * qdd
            al[cb, 1] += 2.0 * c1 + z1 * qdd
            al[cb, 2] += 2.0 * c2 + z2 * qdd
    for b in range(nb):
        for c in range(3):
            f[b, c] = 0.0
            n[b, c] = 0.0
    # Inward pass: each body's own wrench, then its subtree's to the parent.
    for b in range(nb - 1, -1, -1):
        Rb = R[b]
        W0, W1, W2 = w[b, 0], w[b, 1], w[b, 2]
        D0, D1, D2 = wd[b, 0], wd[b, 1], wd[b, 2]
        cl0, cl1, cl2 = com_local[b, 0], com_local[b, 1], com_local[b, 2]
        h0 = Rb[0, 0] * cl0 + Rb[0, 1] * cl1 + Rb[0, 2] * cl2  # ρ = c − p_b = R_b c_local
        h1 = Rb[1, 0] * cl0 + Rb[1, 1] * cl1 + Rb[1, 2] * cl2
        h2 = Rb[2, 0] * cl0 + Rb[2, 1] * cl1 + Rb[2, 2] * cl2
        e0 = W1 * h2 - W2 * h1
        e1 = W2 * h0 - W0 * h2
        e2 = W0 * h1 - W1 * h0
        m = mass[b]
        F0 = m * (al[b, 0] + (D1 * h2 - D2 * h1) + (W1 * e2 - W2 * e1))
        F1 = m * (al[b, 1] + (D2 * h0 - D0 * h2) + (W2 * e0 - W0 * e2))
        F2 = m * (al[b, 2] + (D0 * h1 - D1 * h0) + (W0 * e1 - W1 * e0))
        # Body frame: ωₗ = Rᵀ ω, ω̇ₗ = Rᵀ ω̇; Nₗ = I ω̇ₗ + ωₗ × I ωₗ; N = R Nₗ.
        l0 = Rb[0, 0] * W0 + Rb[1, 0] * W1 + Rb[2, 0] * W2
        l1 = Rb[0, 1] * W0 + Rb[1, 1] * W1 + Rb[2, 1] * W2
        l2 = Rb[0, 2] * W0 + Rb[1, 2] * W1 + Rb[2, 2] * W2
        d0 = Rb[0, 0] * D0 + Rb[1, 0] * D1 + Rb[2, 0] * D2
        d1 = Rb[0, 1] * D0 + Rb[1, 1] * D1 + Rb[2, 1] * D2
        d2 = Rb[0, 2] * D0 + Rb[1, 2] * D1 + Rb[2, 2] * D2
        Ib = inertia[b]
        i0 = Ib[0, 0] * l0 + Ib[0, 1] * l1 + Ib[0, 2] * l2
        i1 = Ib[1, 0] * l0 + Ib[1, 1] * l1 + Ib[1, 2] * l2
        i2 = Ib[2, 0] * l0 + Ib[2, 1] * l1 + Ib[2, 2] * l2
        N0 = Ib[0, 0] * d0 + Ib[0, 1] * d1 + Ib[0, 2] * d2 + (l1 * i2 - l2 * i1)
        N1 = Ib[1, 0] * d0 + Ib[1, 1] * d1 + Ib[1, 2] * d2 + (l2 * i0 - l0 * i2)
        N2 = Ib[2, 0] * d0 + Ib[2, 1] * d1 + Ib[2, 2] * d2 + (l0 * i1 - l1 * i0)
        fb0 = f[b, 0] + F0
        fb1 = f[b, 1] + F1
        fb2 = f[b, 2] + F2
        nb0 = n[b, 0] + (Rb[0, 0] * N0 + Rb[0, 1] * N1 + Rb[0, 2] * N2) + (h1 * F2 - h2 * F1)
        nb1 = n[b, 1] + (Rb[1, 0] * N0 + Rb[1, 1] * N1 + Rb[1, 2] * N2) + (h2 * F0 - h0 * F2)
        nb2 = n[b, 2] + (Rb[2, 0] * N0 + Rb[2, 1] * N1 + Rb[2, 2] * N2) + (h0 * F1 - h1 * F0)
        if b == 0:
            f[0, 0], f[0, 1], f[0, 2] = fb0, fb1, fb2
            n[0, 0], n[0, 1], n[0, 2] = nb0, nb1, nb2
            break
        j = b - 1
        k = off + j
        z0, z1, z2 = zz[b, 0], zz[b, 1], zz[b, 2]
        if jrev[j]:
            t = z0 * nb0 + z1 * nb1 + z2 * nb2
        else:
            t = z0 * fb0 + z1 * fb1 + z2 * fb2
        tau[k] = t + armature[k] * as_[k] if use_a else t
        pb = jpar[j]
        r0, r1, r2 = rr[b, 0], rr[b, 1], rr[b, 2]
        f[pb, 0] += fb0
        f[pb, 1] += fb1
        f[pb, 2] += fb2
        n[pb, 0] += nb0 + (r1 * fb2 - r2 * fb1)
        n[pb, 1] += nb1 + (r2 * fb0 - r0 * fb2)
        n[pb, 2] += nb2 + (r0 * fb1 - r1 * fb0)
    if floating:
        R0 = R[0]
        for c in range(3):
            t0 = R0[0, c] * f[0, 0] + R0[1, c] * f[0, 1] + R0[2, c] * f[0, 2]
            t1 = R0[0, c] * n[0, 0] + R0[1, c] * n[0, 1] + R0[2, c] * n[0, 2]
            tau[c] = t0 + armature[c] * as_[c] if use_a else t0
            tau[3 + c] = t1 + armature[3 + c] * as_[3 + c] if use_a else t1


# ------------------------------------------------------------ the model ---
# The model as the robot's two packed buffers (``fb`` float64 rows of 3, ``ib`` int64;
# mtr_dyn.compiled.packing.Packed, header layout.HEADER):
# numba's dispatcher checks each argument's type on every call (~0.15 µs an array), so
# two arrays instead of fifteen keep a one-state call short; the views are cut here.
@njit(cache=True, nogil=True)
def _unpack(fb, ib):
    floating = ib[0] != 0
    nj, nb, nv = ib[1], ib[2], ib[3]
    jC = fb[ib[6] : ib[6] + 9 * nj].reshape((nj, 3, 3, 3))
    jp = fb[ib[7] : ib[7] + nj]
    jPa = fb[ib[8] : ib[8] + nj]
    jaxis = fb[ib[9] : ib[9] + nj]
    com_local = fb[ib[10] : ib[10] + nb]
    inertia = fb[ib[11] : ib[11] + 3 * nb].reshape((nb, 3, 3))
    flat = fb[ib[13] :].reshape(3 * (fb.shape[0] - ib[13]))
    mass = flat[:nb]
    armature = flat[nb : nb + nv]
    jpar = ib[ib[14] : ib[14] + nj]
    jrev = ib[ib[15] : ib[15] + nj]
    return floating, jpar, jrev, jC, jp, jPa, jaxis, mass, com_local, inertia, armature


@njit(cache=True, nogil=True)
def _work(nb):
    """The work arrays of :func:`_rnea_state`, views of one allocation (a one-state call
    pays one allocation, not eight)."""
    buf = np.empty(30 * nb)
    R = buf[: 9 * nb].reshape((nb, 3, 3))
    rest = buf[9 * nb :].reshape((7, nb, 3))
    return R, rest[0], rest[1], rest[2], rest[3], rest[4], rest[5], rest[6]


@njit(cache=True, nogil=True, fastmath=FAST)
def rnea_batch(q, v, a, use_v, use_a, gravity, fb, ib, out):
    """``out[s] = D q̈ + C q̇ + g`` (B, nv) by the Newton-Euler recursion (module docstring).

    ``use_v`` / ``use_a`` False: v / a are not read past row 0 (pass a (1, nv) row).
    """
    fl, jpar, jrev, jC, jp, jPa, jaxis, mass, com_local, inertia, arm = _unpack(fb, ib)
    nb = com_local.shape[0]
    R, rr, zz, w, wd, al, f, n = _work(nb)
    for s in range(q.shape[0]):
        _rnea_state(
            q[s], v[s] if use_v else v[0], a[s] if use_a else a[0], use_v, use_a, gravity,
            fl, jpar, jrev, jC, jp, jPa, jaxis, mass, com_local, inertia, arm,
            R, rr, zz, w, wd, al, f, n, out[s],
        )  # fmt: skip


# -------------------------------------------------------- tree Cholesky ---
# Featherstone's LTL factorisation ``D = Lᵀ L`` for a tree: ``D_ij ≠ 0`` only when
# column j is an ancestor of column i or the reverse (``colsup[i, :ncs[i]]``: the
# ancestors of i, increasing, ending with i). Eliminating from the last column up,
# row k only touches the rows of k's ancestors, at their ancestors' columns, so there
# is no fill-in outside the pattern and the cost is ``Σ_k depth_k² / 2`` instead of
# ``n³/6``. Stored packed by ancestors, ``P[i, u] = L[i, colsup[i, u]]`` (the diagonal
# at ``u = ncs[i] − 1``): the ancestors of an ancestor i = colsup[k, t] of k are the
# prefix ``colsup[k, :t + 1]``, so the update of row i by row k is the contiguous
# ``P[i, :t + 1] −= P[k, t] P[k, :t + 1]`` (an axpy the compiler vectorises, no gather).
@njit(cache=True, nogil=True, fastmath=FAST)
def _pack(D, ncs, colsup, P):
    """``P[i, u] = D[i, colsup[i, u]]`` for ``u < ncs[i]`` (the tree's lower triangle)."""
    for i in range(D.shape[0]):
        Di = D[i]
        Pi = P[i]
        for u in range(ncs[i]):
            Pi[u] = Di[colsup[i, u]]


@njit(cache=True, nogil=True, fastmath=FAST)
def _factor_packed(P, ncs, colsup):
    """``P ← L`` packed (``Lᵀ L`` = the packed D); False if D is not positive definite
    (a pivot ≤ 0 or not finite)."""
    n = P.shape[0]
    for k in range(n - 1, -1, -1):
        m = ncs[k] - 1
        Pk = P[k]
        x = Pk[m]
        if not (x > 0.0) or not math.isfinite(x):
            return False
        d = math.sqrt(x)
        Pk[m] = d
        for u in range(m):
            Pk[u] /= d
        for t in range(m):
            Pi = P[colsup[k, t]]
            lkt = Pk[t]
            for u in range(t + 1):
                Pi[u] -= lkt * Pk[u]
    return True


@njit(cache=True, nogil=True, fastmath=FAST)
def _solve_packed(P, ncs, colsup, x):
    """``x ← (Lᵀ L)⁻¹ x`` in place: ``Lᵀ y = x`` from the leaves up, then ``L x = y`` from
    the root down (each a walk over the ancestors)."""
    n = P.shape[0]
    for i in range(n - 1, -1, -1):
        m = ncs[i] - 1
        yi = x[i] / P[i, m]
        x[i] = yi
        for t in range(m):
            x[colsup[i, t]] -= P[i, t] * yi
    for i in range(n):
        m = ncs[i] - 1
        acc = x[i]
        for t in range(m):
            acc -= P[i, t] * x[colsup[i, t]]
        x[i] = acc / P[i, m]


@njit(cache=True, nogil=True, fastmath=FAST)
def tree_ltl(D, ncs, colsup):
    """``D = Lᵀ L`` in place (the tree pattern of D's lower triangle becomes L); False if
    D is not positive definite. The packed factorisation above, unpacked (for tests)."""
    n = D.shape[0]
    P = np.zeros((n, colsup.shape[1]))
    _pack(D, ncs, colsup, P)
    if not _factor_packed(P, ncs, colsup):
        return False
    for i in range(n):
        for u in range(ncs[i]):
            D[i, colsup[i, u]] = P[i, u]
    return True


@njit(cache=True, nogil=True, fastmath=FAST)
def tree_cholesky_solve_batch(D, X, ncs, colsup, ok):
    """``X[s] ← D[s]⁻¹ X[s]`` (B, n) for SPD D of tree sparsity (D is only read);
    ``ok[s] = 0`` where D[s] is not positive definite (X[s] then unset)."""
    P = np.zeros((D.shape[1], colsup.shape[1]))
    for s in range(D.shape[0]):
        _pack(D[s], ncs, colsup, P)
        good = _factor_packed(P, ncs, colsup)
        ok[s] = 1 if good else 0
        if good:
            _solve_packed(P, ncs, colsup, X[s])
