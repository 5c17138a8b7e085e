"""Reference: the tensor route to C(q, q̇): body Jacobian columns, ∂D/∂q, the Christoffel
contraction and the Boltzmann-Hamel term (formulas: :mod:`mtr_dyn.dynamics.euler_lagrange`).

The reference of the compiled C(q, q̇) (:mod:`mtr_dyn.compiled.kernels.coriolis`) and,
by :func:`mass_matrix_from_columns`, of every fast D; it is also the path that runs where
nothing faster exists (∂D/∂q, the Christoffel symbols, C without numba or with ball joints).

Used by :func:`mtr_dyn.coriolis_matrix`, :func:`mtr_dyn.christoffel`,
:func:`mtr_dyn.mass_matrix_derivatives` and :mod:`mtr_dyn.dynamics.mass_matrix_hessian`;
``mass_matrix_from_columns`` is the literal ``D = Σ_b J_bᵀ M_b J_b`` from these
columns (the tests' reference for the fast paths). Shapes batch first (B, ...).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from mtr_dyn.kinematics.forward import Kinematics
from mtr_dyn.model.robot import Robot
from mtr_dyn.model.rotations import cross, skew

Array = NDArray[np.float64]


@dataclass(frozen=True)
class BodyColumns:
    """Jacobian columns of one body's centre of mass, restricted to its support.

    Attributes:
        cols: (n_b,) indices into v of the columns that can be nonzero.
        axes: (B, n_b, 3) world axis of each column (base columns: ``R e_a``).
        revolute: (n_b,) True where the column rotates (revolute joints, base ω, balls).
        is_joint: (n_b,) True for joint columns (False for base columns).
        joint: (n_b,) the joint of each column (-1 for base columns).
        ball: (n_b,) True for the columns of ball joints.
        Jv: (B, n_b, 3) linear columns at the com (m/s per unit rate), world frame.
        Jw: (B, n_b, 3) angular columns (rad/s per unit rate), world frame.
        inertia_world: (B, 3, 3) ``R I Rᵀ`` about the com.
        mass: body mass (kg).
    """

    cols: Array
    axes: Array
    revolute: Array
    is_joint: Array
    joint: Array
    ball: Array
    Jv: Array
    Jw: Array
    inertia_world: Array
    mass: float


def body_columns(robot: Robot, kin: Kinematics) -> list[BodyColumns]:
    """The com Jacobian columns of every body (lecture: ``J_vci``, ``J_ωi``)."""
    out = []
    B = kin.R.shape[0]
    off = robot.base_nv
    dof_joint = robot.dof_joint()
    for b, body in enumerate(robot.bodies):
        support = robot.support_dofs(b)
        c = kin.com[:, b]
        n_b = off + len(support)
        axes = np.zeros((B, n_b, 3))
        Jv = np.zeros((B, n_b, 3))
        Jw = np.zeros((B, n_b, 3))
        revolute = np.zeros(n_b, dtype=bool)
        is_joint = np.zeros(n_b, dtype=bool)
        joint = np.full(n_b, -1, dtype=int)
        ball = np.zeros(n_b, dtype=bool)
        cols = np.zeros(n_b, dtype=int)
        if robot.floating_base:
            R0 = kin.R[:, 0]
            axes[:, 0:3] = np.swapaxes(R0, 1, 2)  # column a is R e_a
            axes[:, 3:6] = axes[:, 0:3]
            Jv[:, 0:3] = axes[:, 0:3]
            Jv[:, 3:6] = cross(axes[:, 3:6], (c - kin.p[:, 0])[:, None, :])
            Jw[:, 3:6] = axes[:, 3:6]
            revolute[3:6] = True
            cols[:6] = np.arange(6)
        for n, col in enumerate(support, start=off):
            d = col - off  # the column among the joint dofs
            z = kin.z[:, d]
            axes[:, n] = z
            cols[n] = col
            is_joint[n] = True
            joint[n] = dof_joint[d]
            ball[n] = robot.joints[joint[n]].is_ball
            if robot.joints[joint[n]].is_revolute:
                revolute[n] = True
                Jv[:, n] = cross(z, c - kin.o[:, d])
                Jw[:, n] = z
            else:
                Jv[:, n] = z
        R = kin.R[:, b]
        Iw = R @ body.inertia @ np.swapaxes(R, 1, 2)
        out.append(
            BodyColumns(cols, axes, revolute, is_joint, joint, ball, Jv, Jw, Iw, body.mass)
        )
    return out


def mass_matrix_from_columns(robot: Robot, columns: list[BodyColumns], B: int) -> Array:
    D = np.zeros((B, robot.nv, robot.nv))
    for bc in columns:
        if bc.cols.size == 0:
            continue
        blk = bc.mass * np.einsum("bic,bjc->bij", bc.Jv, bc.Jv)
        IJw = np.einsum("bcd,bjd->bcj", bc.inertia_world, bc.Jw)
        blk += np.einsum("bic,bcj->bij", bc.Jw, IJw)
        D[:, bc.cols[:, None], bc.cols[None, :]] += blk
    idx = np.arange(robot.nv)
    D[:, idx, idx] += robot.armature
    return D


def mass_matrix_derivatives_from_columns(robot: Robot, columns: list[BodyColumns], B: int) -> Array:
    """``dD[b, k] = ∂D/∂q_k`` (B, nv, nv, nv), exact; zero along base directions."""
    n = robot.nv
    dD = np.zeros((B, n, n, n))
    for bc in columns:
        nb = bc.cols.size
        if nb == 0 or not np.any(bc.is_joint):
            continue
        order = np.arange(nb)
        # X[:, a, c] = axis_a × Jv_c, Y[:, a, c] = axis_a × Jw_c   (B, nb, nb, 3)
        X = cross(bc.axes[:, :, None, :], bc.Jv[:, None, :, :])
        Y = cross(bc.axes[:, :, None, :], bc.Jw[:, None, :, :])
        kk = np.nonzero(bc.is_joint)[0]  # derivative directions: joint columns only
        # Columns of one ball joint all turn with each other (module docstring).
        same_ball = bc.ball[kk][:, None] & (bc.joint[kk][:, None] == bc.joint[None, :])
        k_le_i = ((order[kk][:, None] <= order[None, :]) | same_ball) & bc.revolute[kk][:, None]
        i_lt_k = (order[None, :] < order[kk][:, None]) & bc.revolute[None, :] & ~same_ball
        # dJv[:, k, i] = z_k × Jv_i (k revolute, k ≤ i or same ball)
        #              + z_i × Jv_k (i revolute, i < k, not the same ball)
        dJv = (
            k_le_i[None, :, :, None] * X[:, kk, :, :]
            + i_lt_k[None, :, :, None] * np.swapaxes(X, 1, 2)[:, kk, :, :]
        )
        dJw = k_le_i[None, :, :, None] * Y[:, kk, :, :]
        Iw = bc.inertia_world
        # ∂𝓘/∂q_k = [z_k]× 𝓘 − 𝓘 [z_k]× for revolute k.
        Zk = skew(bc.axes[:, kk, :]) * bc.revolute[kk][None, :, None, None]
        dIw = Zk @ Iw[:, None] - Iw[:, None] @ Zk
        t = bc.mass * np.einsum("bkic,bjc->bkij", dJv, bc.Jv)
        IJw = np.einsum("bcd,bjd->bcj", Iw, bc.Jw)  # (B, 3, nb)
        t += np.einsum("bkic,bcj->bkij", dJw, IJw)
        t = t + np.swapaxes(t, 2, 3)
        t += np.einsum("bic,bkcd,bjd->bkij", bc.Jw, dIw, bc.Jw)
        cols = bc.cols
        dD[:, cols[kk][:, None, None], cols[None, :, None], cols[None, None, :]] += t
    return dD


def has_hamel(robot: Robot) -> bool:
    """True when some velocity is a quasi-velocity (floating base or a ball joint)."""
    return robot.floating_base or robot.has_ball


def hamel(robot: Robot, D: Array, v: Array) -> Array:
    """``H`` (B, nv, nv): the Boltzmann-Hamel correction (module docstring).

    Base block ``H(p_b)`` with ``p_b = (D v)[:6]``; each ball joint's block
    ``[p_ball]×`` with ``p_ball = (D v)`` at its three rows.
    """
    H = np.zeros((v.shape[0], robot.nv, robot.nv))
    if robot.floating_base:
        p = np.einsum("bij,bj->bi", D[:, :6, :], v)
        Pl, Pa = skew(p[:, :3]), skew(p[:, 3:6])
        H[:, 0:3, 3:6] = Pl
        H[:, 3:6, 0:3] = Pl
        H[:, 3:6, 3:6] = Pa
    for j, joint in enumerate(robot.joints):
        if joint.is_ball:
            s = robot.v_index(j)
            p = np.einsum("bij,bj->bi", D[:, s : s + 3, :], v)
            H[:, s : s + 3, s : s + 3] = skew(p)
    return H


def coriolis_from(dD: Array, v: Array) -> Array:
    """``C_kj = ½ (Σ_i v_i ∂_i d_kj + Σ_i v_i ∂_j d_ki − Σ_i v_i ∂_k d_ij)``."""
    Ddot = np.einsum("bikj,bi->bkj", dD, v)
    A = np.einsum("bjki,bi->bkj", dD, v)
    T = np.einsum("bkij,bi->bkj", dD, v)
    return 0.5 * (Ddot + A - T)
