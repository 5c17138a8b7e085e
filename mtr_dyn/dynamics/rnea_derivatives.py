"""Live: ∂τ/∂q and ∂τ/∂q̇ of ``τ = D q̈ + C q̇ + g``, exact, by differentiating the lecture's
Jacobian columns as rigid motions (the kernel behind :mod:`mtr_dyn.dynamics.derivatives`).

Columns. Write every entry k of v as a twist ``S_k = (z_k, o_k × z_k)`` (revolute,
ball, base rotation: angular part first, linear part the velocity of the point at
the world origin) or ``S_k = (0, z_k)`` (prismatic, base translation), world frame.
These are the lecture's Jacobian columns ``[J_ω; J_v]`` moved from the com to the
world origin, so that one column serves every body. With the body twists
``V_b = Σ_{k∈supp b} S_k q̇_k``, the accelerations ``A_b = A_g + Σ_k S_k q̈_k + (V_{β k}
× S_k) q̇_k`` (``A_g = (0, −g)``: gravity as an upward acceleration of the world,
``β k`` the body that carries axis k) and the spatial inertia ``I_b`` of body b about
the world origin, the virtual-work form of the lecture's ``D q̈ + C q̇ + g`` is

    ``τ_k = S_kᵀ F_{β k}``,  ``F_b = Σ_{b' ⪰ b} f_b'``,  ``f_b = I_b A_b + V_b ×* I_b V_b``.

(``D = Σ_b J_bᵀ M_b J_b`` is ``Σ_b S_bᵀ I_b S_b``; :mod:`mtr_dyn.dynamics.fast.dispatch` evaluates
the same sum at the com.) Cross products: ``(ω, v) × (ω', v') = (ω × ω', ω × v' + v ×
ω')`` on twists and ``(ω, v) ×* (n, f) = (ω × n + v × f, ω × f)`` on wrenches.

The one rule. Moving q_l by ε (along the tangent direction ``X_l``, see below) turns
everything beyond joint l rigidly by ``exp(ε S_l)``: a twist S attached there
changes by ``S_l × S``, an inertia by ``S_l ×* I − I S_l ×``, and nothing before the
joint moves. That is the lecture's column rule ``∂z_i/∂q_l = z_l × z_i`` (and the
prismatic ``∂o_i/∂q_l = z_l``) in one line. Write ``λ`` for the body before joint l
(the world for a base column: ``V_λ = 0``, ``A_λ = A_g``) and ``W_b = V_b − V_λ`` for
the part of ``V_b`` that moves with the joint. Then, for b beyond l,

* ``∂V_b/∂q_l = S_l × W_b``;
* ``∂A_b/∂q_l = S_l × (A_b − A_λ) + (V_λ × S_l) × W_b``: the moved columns' ``S_k``
  and the moved velocities in ``V_{β k} × S_k`` each turn; the Jacobi identity
  ``V × (S_l × S) − S_l × (V × S) = (V × S_l) × S`` collects what ``V_λ`` adds;
* ``∂τ_k/∂q_l = S_kᵀ ∂F_{β k}/∂q_l + (S_l × S_k)ᵀ F_{β k}`` (the second term where axis
  k is beyond l, i.e. l ∈ supp β k).

Velocities: ``∂V_b/∂q̇_l = S_l`` and ``∂A_b/∂q̇_l = V_{β l} × S_l + S_l × W_b`` for b
beyond l; ``∂τ_k/∂q̇_l = S_kᵀ ∂F_{β k}/∂q̇_l``.

Tangent space (floating base, ball joints), as Pinocchio: column l is the
derivative along the direction ``X_l`` that v measures
(:func:`mtr_dyn.model.configuration.integrate`: the base moves by ``T exp(ε e_l)``, a ball by
``R exp(ε [e_a]×)``). Along ``X_l`` the base's (or ball's) whole subtree turns by
``exp(ε S_l)`` in the world, its own columns ``S_a = Ad_T e_a`` included, so the rule
above holds with "beyond l" meaning "carried by the base or the ball's child" for
every column of the group (``β k`` is the child body for every column: for a
1-dof joint ``V_child × S_k = V_parent × S_k`` since ``S_k × S_k = 0``). The
Boltzmann-Hamel terms of :mod:`mtr_dyn.dynamics.euler_lagrange` need nothing extra: the
virtual-work form above is valid for quasi-velocities.

Split. τ is linear in (q̈, A_g) and quadratic in q̇, and so is each derivative:
evaluated with q̇ = 0, A_g = 0 it is ``∂D/∂q · q̈``; with q̈ = 0, A_g = 0 it is
``∂(C q̇)/∂q``; with q̇ = q̈ = 0 it is ``∂g/∂q``.

Cost per state: O(Σ_b |supp b| + nb · nv) six-vectors (O(nv²) on a chain), no
(nv, nv, nv) tensor. Units: ``∂τ_i/∂q_l`` in N m/rad, N/rad, N m/m, N/m; base rows
and columns in the base frame (as v).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from mtr_dyn.compiled.numba_switch import kernel_path
from mtr_dyn.compiled.packing import packed, tree
from mtr_dyn.kinematics.forward import forward_kinematics_batch
from mtr_dyn.model.robot import Robot
from mtr_dyn.model.rotations import cross, skew

Array = NDArray[np.float64]


def motion_cross(m: Array, s: Array) -> Array:
    """``m × s`` of twists ``(ω, v)`` over the last axis (6), broadcasting."""
    w, v = m[..., :3], m[..., 3:]
    ws, vs = s[..., :3], s[..., 3:]
    return np.concatenate([cross(w, ws), cross(w, vs) + cross(v, ws)], axis=-1)


def force_cross(m: Array, f: Array) -> Array:
    """``m ×* f`` of a twist ``(ω, v)`` on a wrench ``(n, f)`` (last axis 6)."""
    w, v = m[..., :3], m[..., 3:]
    n, fl = f[..., :3], f[..., 3:]
    return np.concatenate([cross(w, n) + cross(v, fl), cross(w, fl)], axis=-1)


def _columns(robot: Robot, kin: object) -> Array:
    """``S`` (B, nv, 6): every column as a world twist at the world origin."""
    B = kin.R.shape[0]  # type: ignore[attr-defined]
    n, off = robot.nv, robot.base_nv
    tr = tree(robot)
    z = np.zeros((B, n, 3))
    o = np.zeros((B, n, 3))
    if robot.floating_base:
        axes = np.swapaxes(kin.R[:, 0], 1, 2)  # type: ignore[attr-defined]  # row a: R e_a
        z[:, 0:3] = axes
        z[:, 3:6] = axes
        o[:, 3:6] = kin.p[:, 0][:, None, :]  # type: ignore[attr-defined]
    z[:, off:] = kin.z  # type: ignore[attr-defined]
    o[:, off:] = kin.o  # type: ignore[attr-defined]
    rev = tr.revolute[None, :, None]
    ang = np.where(rev, z, 0.0)
    lin = np.where(rev, cross(o, z), z)
    return np.concatenate([ang, lin], axis=-1)


def _inertias(robot: Robot, kin: object) -> Array:
    """``I_b`` (B, nb, 6, 6): spatial inertia of every body about the world origin,
    world frame, acting on ``(ω, v)``: ``(𝓘_c ω + c × h, h)`` with ``h = m (v + ω × c)``."""
    R = kin.R  # type: ignore[attr-defined]
    c = kin.com  # type: ignore[attr-defined]
    mass = np.array([b.mass for b in robot.bodies])
    inertia = np.stack([b.inertia for b in robot.bodies])
    Ic = R @ inertia[None] @ np.swapaxes(R, -1, -2)
    C = skew(c)
    m = mass[None, :, None, None]
    out = np.empty(R.shape[:2] + (6, 6))
    out[..., :3, :3] = Ic - m * (C @ C)
    out[..., :3, 3:] = m * C
    out[..., 3:, :3] = -m * C
    out[..., 3:, 3:] = m * np.eye(3)
    return out


def _apply(I: Array, x: Array) -> Array:
    return np.einsum("...ij,...j->...i", I, x)


def inverse_dynamics_derivatives_batch(
    robot: Robot, q: Array, v: Array, a: Array, *, gravity: bool = True, numba: bool | None = None
) -> tuple[Array, Array]:
    """``(∂τ/∂q, ∂τ/∂q̇)`` (B, nv, nv) each, ``[i, l] = ∂τ_i/∂x_l`` (module docstring).

    ``gravity=False`` drops ``A_g``: with ``v = 0`` that leaves ``∂D/∂q · q̈``, with
    ``a = 0`` ``∂(C q̇)/∂q`` (the split of the module docstring). ``numba``: as the
    chunk functions of :mod:`mtr_dyn.dynamics.fast.dispatch` (None: the compiled loop of
    :mod:`mtr_dyn.compiled.kernels.rnea_derivatives` when numba imports and the robot has no
    ball
    joint; the numpy path is the reference the tests hold it to).
    """
    if kernel_path(robot, numba):
        return _compiled(robot, q, v, a, gravity)
    return _numpy_batch(robot, q, v, a, gravity)


def _gravity_acceleration(robot: Robot, gravity: bool) -> Array:
    """``A_g = (0, −g)`` (or 0): gravity as an upward acceleration of the world."""
    Ag = np.zeros(6)
    if gravity:
        Ag[3:] = -np.asarray(robot.gravity, dtype=float)
    return Ag


def _compiled(robot: Robot, q: Array, v: Array, a: Array, gravity: bool) -> tuple[Array, Array]:
    from mtr_dyn.compiled.kernels import rnea_derivatives as kernels

    pk = packed(robot)
    B, n = q.shape[0], robot.nv
    dq = np.empty((B, n, n))
    dv = np.empty((B, n, n))
    c = np.ascontiguousarray
    kernels.rnea_derivatives_batch(
        c(q, dtype=float), c(v, dtype=float), c(a, dtype=float),
        _gravity_acceleration(robot, gravity), pk.floating, pk.jpar, pk.jrev, pk.jC, pk.jp,
        pk.jPa, pk.jaxis, pk.mass, pk.com, pk.inertia, pk.parent, pk.carrier,
        pk.before, pk.sup, pk.nsup, pk.col_rev, dq, dv,
    )  # fmt: skip
    return dq, dv


def _numpy_batch(robot: Robot, q: Array, v: Array, a: Array, gravity: bool) -> tuple[Array, Array]:
    kin = forward_kinematics_batch(robot, q)
    tr = tree(robot)
    B, n, nb = q.shape[0], robot.nv, len(robot.bodies)
    S = _columns(robot, kin)  # (B, n, 6)
    I = _inertias(robot, kin)  # (B, nb, 6, 6)
    # Forward pass: body twists and accelerations (A includes gravity as A_g).
    Ag = _gravity_acceleration(robot, gravity)
    V = np.zeros((B, nb + 1, 6))  # index nb is the world (V = 0, A = A_g)
    A = np.zeros((B, nb + 1, 6))
    A[:, nb] = Ag
    cols_of = [np.nonzero(tr.carrier == b)[0] for b in range(nb)]
    for b in range(nb):
        p = tr.parent[b]
        k = cols_of[b]
        V[:, b] = V[:, p] + np.einsum("bkc,bk->bc", S[:, k], v[:, k])
        Sdot = motion_cross(V[:, b][:, None, :], S[:, k])
        A[:, b] = A[:, p] + np.einsum("bkc,bk->bc", S[:, k], a[:, k])
        A[:, b] += np.einsum("bkc,bk->bc", Sdot, v[:, k])
    Vb, Ab = V[:, :nb], A[:, :nb]
    h = _apply(I, Vb)  # momenta (B, nb, 6)
    f = _apply(I, Ab) + force_cross(Vb, h)
    F = f.copy()
    for b in range(nb - 1, 0, -1):
        F[:, tr.parent[b]] += F[:, b]
    # Every (body b, column l) with l in supp b: the derivative of f_b along l.
    pb, pl = tr.pair_body, tr.pair_col
    lam = tr.before[pl]  # -1 -> index nb, the world
    Sl = S[:, pl]
    Vl, Al = V[:, lam], A[:, lam]
    W = Vb[:, pb] - Vl
    Ip, Vp, Ap, hp = I[:, pb], Vb[:, pb], Ab[:, pb], h[:, pb]
    dV = motion_cross(Sl, W)
    dA = motion_cross(Sl, Ap - Al) + motion_cross(motion_cross(Vl, Sl), W)

    def dI_apply(x: Array) -> Array:  # (S_l ×* I − I S_l ×) x
        return force_cross(Sl, _apply(Ip, x)) - _apply(Ip, motion_cross(Sl, x))

    df_q = (
        dI_apply(Ap)
        + _apply(Ip, dA)
        + force_cross(dV, hp)
        + force_cross(Vp, dI_apply(Vp))
        + force_cross(Vp, _apply(Ip, dV))
    )
    dA_v = motion_cross(V[:, tr.carrier[pl]], Sl) + motion_cross(Sl, W)
    df_v = _apply(Ip, dA_v) + force_cross(Sl, hp) + force_cross(Vp, _apply(Ip, Sl))
    dFq = np.zeros((B, nb, n, 6))
    dFv = np.zeros((B, nb, n, 6))
    dFq[:, pb, pl] = df_q
    dFv[:, pb, pl] = df_v
    for b in range(nb - 1, 0, -1):
        dFq[:, tr.parent[b]] += dFq[:, b]
        dFv[:, tr.parent[b]] += dFv[:, b]
    car = tr.carrier
    dtau_dq = np.einsum("bkc,bklc->bkl", S, dFq[:, car])
    # (S_l × S_k)ᵀ F_βk where axis k is beyond l.
    SlSk = motion_cross(S[:, None, :, :], S[:, :, None, :])  # [b, k, l] = S_l × S_k
    turn = np.einsum("bklc,bkc->bkl", SlSk, F[:, car])
    dtau_dq += turn * tr.moves_axis.T[None]
    dtau_dv = np.einsum("bkc,bklc->bkl", S, dFv[:, car])
    return dtau_dq, dtau_dv
