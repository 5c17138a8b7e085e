"""Reference: recursive Newton-Euler inverse dynamics in numpy, world frame: the independent
twin of the Euler-Lagrange formulas (the dynamic form of REMINDER 8's force recursion).

:func:`newton_euler_numpy` is the reference; :func:`newton_euler` runs the live compiled
recursion (:mod:`mtr_dyn.compiled.kernels.rnea`) when it can, else this one.

Outward pass (root to leaves), for body c moved by joint j from parent p, with
``r = p_c − p_p`` and the world axis ``z_j``:

* revolute: ``ω_c = ω_p + z q̇``, ``ω̇_c = ω̇_p + z q̈ + ω_p × z q̇``,
  ``a_c = a_p + ω̇_p × r + ω_p × (ω_p × r)``;
* prismatic: ``ω_c = ω_p``, ``ω̇_c = ω̇_p``,
  ``a_c = a_p + ω̇_p × r + ω_p × (ω_p × r) + 2 ω_p × z q̇ + z q̈``;

* ball (``w = R_c ω_rel``, ``ω_rel`` = v of the joint, child frame):
  ``ω_c = ω_p + w``, ``ω̇_c = ω̇_p + R_c ω̇_rel + ω_p × w`` (since
  ``d/dt (R_c ω_rel) = ω_c × w + R_c ω̇_rel`` and ``w × w = 0``), ``a_c`` as revolute;

(a: acceleration of the body-frame origin). At the com ``a_ci = a_c + ω̇ × ρ +
ω × (ω × ρ)`` with ``ρ = r_ci − p_c``, and the body needs the force
``F = m (a_ci − g)`` and the moment about its com ``N = 𝓘 ω̇ + ω × 𝓘 ω``.

Inward pass: the wrench joint j transmits to its subtree, with moments about
``o_j``: ``f_j = F_c + Σ f_k``, ``n_j = N_c + (r_cc − o_j) × F_c + Σ (n_k + (o_k − o_j) ×
f_k)`` over child joints k; then ``τ_j = z_jᵀ n_j`` (revolute) or ``z_jᵀ f_j``
(prismatic), or ``R_cᵀ n_j`` (ball: the moment in the child frame), plus
``armature_j q̈_j``.

Floating base with ``v = (Rᵀ ṗ, ω_b)``: ``ω = R ω_b``, ``ω̇ = R ω̇_b`` and
``p̈ = R (v̇_lin + ω_b × v_lin)`` (since ``ṗ = R v_lin``); the base entries of τ are
the total wrench on the base, ``(Rᵀ f, Rᵀ n)`` with n about the base origin.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from mtr_dyn.compiled.numba_switch import kernel_path
from mtr_dyn.dynamics.fast import rnea_path
from mtr_dyn.kinematics.forward import forward_kinematics_batch
from mtr_dyn.model.robot import Robot
from mtr_dyn.model.rotations import cross
from mtr_dyn.model.state import configuration, matching, result

Array = NDArray[np.float64]


def newton_euler(
    robot: Robot,
    q: object,
    qd: object,
    qdd: object,
    *,
    gravity: bool = True,
    numba: bool | None = None,
) -> Array:
    """Joint forces ``τ`` (nv,) [N, N m] (or (B, nv)) by recursive Newton-Euler.

    The recursion of the module docstring, compiled (:mod:`mtr_dyn.compiled.kernels.rnea`, one
    pass per state, O(n)) when numba imports and the robot has no ball joint, else
    in numpy (:func:`newton_euler_numpy`, the reference); ``numba``: None picks, as
    :func:`mtr_dyn.dynamics.fast.dispatch.bias_chunk` does; False forces numpy.
    """
    qb, single = configuration(robot, q)
    B = qb.shape[0]
    v = matching(robot, qd, B, "qd")
    a = matching(robot, qdd, B, "qdd")
    if kernel_path(robot, numba):
        tau = rnea_path.bias(robot, qb, v, a, gravity=gravity)
    else:
        tau = newton_euler_numpy(robot, qb, v, a, gravity=gravity)
    return result(tau, single, "newton_euler", robot, q=qb, qd=v, qdd=a)


def newton_euler_numpy(
    robot: Robot, qb: Array, v: Array, a: Array, *, gravity: bool = True
) -> Array:
    """The recursion in numpy over a validated batch (B, nq), (B, nv), (B, nv) -> (B, nv)."""
    B = qb.shape[0]
    kin = forward_kinematics_batch(robot, qb)
    nb = len(robot.bodies)
    g = robot.gravity if gravity else np.zeros(3)
    w = np.zeros((B, nb, 3))
    wd = np.zeros((B, nb, 3))
    acc = np.zeros((B, nb, 3))
    off = robot.base_nv
    if robot.floating_base:
        R0 = kin.R[:, 0]
        w[:, 0] = np.einsum("bij,bj->bi", R0, v[:, 3:6])
        wd[:, 0] = np.einsum("bij,bj->bi", R0, a[:, 3:6])
        acc[:, 0] = np.einsum("bij,bj->bi", R0, a[:, 0:3] + cross(v[:, 3:6], v[:, 0:3]))
    for j, joint in enumerate(robot.joints):
        p, c = joint.parent, joint.child
        s = robot.v_index(j)  # its v entries, and its columns of kin.z at s - off
        r = kin.p[:, c] - kin.p[:, p]
        wp = w[:, p]
        acc[:, c] = acc[:, p] + cross(wd[:, p], r) + cross(wp, cross(wp, r))
        if joint.is_ball:
            Rc = kin.R[:, c]
            w_rel = np.einsum("bij,bj->bi", Rc, v[:, s : s + 3])
            w[:, c] = wp + w_rel
            wd[:, c] = wd[:, p] + np.einsum("bij,bj->bi", Rc, a[:, s : s + 3]) + cross(wp, w_rel)
            continue
        z = kin.z[:, s - off]
        qd_j = v[:, s, None]
        qdd_j = a[:, s, None]
        if joint.is_revolute:
            w[:, c] = wp + z * qd_j
            wd[:, c] = wd[:, p] + z * qdd_j + cross(wp, z) * qd_j
        else:
            w[:, c] = wp
            wd[:, c] = wd[:, p]
            acc[:, c] += 2.0 * cross(wp, z) * qd_j + z * qdd_j
    f = np.zeros((B, nb, 3))  # force on the subtree of each body
    n = np.zeros((B, nb, 3))  # moment about the body origin p_c
    for c in range(nb - 1, -1, -1):
        body = robot.bodies[c]
        R = kin.R[:, c]
        Iw = R @ body.inertia @ np.swapaxes(R, 1, 2)
        rho = kin.com[:, c] - kin.p[:, c]
        a_com = acc[:, c] + cross(wd[:, c], rho) + cross(w[:, c], cross(w[:, c], rho))
        F = body.mass * (a_com - g)
        Iw_w = np.einsum("bij,bj->bi", Iw, w[:, c])
        N = np.einsum("bij,bj->bi", Iw, wd[:, c]) + cross(w[:, c], Iw_w)
        f[:, c] += F
        n[:, c] += N + cross(rho, F)
        if c > 0:
            joint = robot.joints[c - 1]
            p = joint.parent
            # Shift the subtree wrench from p_c to p_p: n_p += n_c + (p_c − p_p) × f_c.
            f[:, p] += f[:, c]
            n[:, p] += n[:, c] + cross(kin.p[:, c] - kin.p[:, p], f[:, c])
    tau = np.zeros((B, robot.nv))
    for j, joint in enumerate(robot.joints):
        c = joint.child
        s = robot.v_index(j)
        if joint.is_ball:  # moment about o_j = p_c, in the child frame
            tau[:, s : s + 3] = np.einsum("bji,bj->bi", kin.R[:, c], n[:, c])
            continue
        z = kin.z[:, s - off]
        if joint.is_revolute:
            # The child origin is the joint origin o_j, so n[:, c] is about o_j.
            tau[:, s] = np.einsum("bi,bi->b", z, n[:, c])
        else:
            tau[:, s] = np.einsum("bi,bi->b", z, f[:, c])
    if robot.floating_base:
        R0 = kin.R[:, 0]
        tau[:, 0:3] = np.einsum("bji,bj->bi", R0, f[:, 0])
        tau[:, 3:6] = np.einsum("bji,bj->bi", R0, n[:, 0])
    tau += robot.armature * a
    return tau
