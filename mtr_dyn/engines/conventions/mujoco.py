"""MuJoCo's layout (:class:`MujocoLayout`) and the maps between it and ours: qpos
``[p, qw, qx, qy, qz, joints]``, qvel ``[ṗ_world, ω_base, joints]``, joints at
``jnt_qposadr``/``jnt_dofadr``; velocities, forces, matrices and Jacobians through the
velocity map S (:func:`mj_velocity_map`). :func:`velocity_product_term` is shared with
Drake, whose base velocity is also ``ṗ_world``. See :mod:`mtr_dyn.engines.conventions`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from mtr_dyn.engines.conventions.common import (
    BALL_NQ,
    FREE_FLYER_NQ,
    FREE_FLYER_NV,
    JointSizes,
    expand,
)
from mtr_dyn.engines.conventions.joints import (
    matrix_from_quat_xyzw,
    quat_wxyz_from_xyzw,
    quat_xyzw_from_wxyz,
)


@dataclass(frozen=True)
class MujocoLayout(JointSizes):
    """Where each of our joints sits in MuJoCo's qpos and qvel.

    Attributes:
        floating: whether a free joint was added on the root body.
        free_qposadr, free_dofadr: addresses of the free joint (-1 if fixed base).
        qposadr, dofadr: ``jnt_qposadr``/``jnt_dofadr`` of each joint of ``joint_names``.
        nq, nv: ``model.nq``, ``model.nv``.
        ball: per joint, True for a ball joint (qpos 4 entries (w, x, y, z), qvel 3 in the
            child frame); empty means no ball joints.
    """

    floating: bool
    joint_names: tuple[str, ...]
    free_qposadr: int
    free_dofadr: int
    qposadr: tuple[int, ...]
    dofadr: tuple[int, ...]
    nq: int
    nv: int
    ball: tuple[bool, ...] = ()

    @property
    def v_index(self) -> np.ndarray:
        """``iv`` with ``v_ours[k] == qvel[iv[k]]`` up to the base rotation (see ``S``)."""
        base = list(range(self.free_dofadr, self.free_dofadr + 6)) if self.floating else []
        return np.array(base + expand(self.dofadr, self.joint_nv), dtype=int)


def mj_qpos_from_ours(q: np.ndarray, lay: MujocoLayout) -> np.ndarray:
    """Our q -> MuJoCo qpos: quaternions (free and ball) reordered to ``(w, x, y, z)``,
    joints by qposadr."""
    q = np.asarray(q, dtype=float)
    qpos = np.zeros(lay.nq)
    k = 0
    if lay.floating:
        k, a = FREE_FLYER_NQ, lay.free_qposadr
        qpos[a:a + 3] = q[:3]
        qpos[a + 3:a + 7] = quat_wxyz_from_xyzw(q[3:7] / np.linalg.norm(q[3:7]))
    for a, n in zip(lay.qposadr, lay.joint_nq, strict=True):
        if n == BALL_NQ:
            qpos[a:a + 4] = quat_wxyz_from_xyzw(q[k:k + 4] / np.linalg.norm(q[k:k + 4]))
        else:
            qpos[a] = q[k]
        k += n
    return qpos


def ours_q_from_mj_qpos(qpos: np.ndarray, lay: MujocoLayout) -> np.ndarray:
    """Inverse of :func:`mj_qpos_from_ours`."""
    qpos = np.asarray(qpos, dtype=float)
    parts = []
    if lay.floating:
        a = lay.free_qposadr
        parts = [qpos[a:a + 3], quat_xyzw_from_wxyz(qpos[a + 3:a + 7])]
    for a, n in zip(lay.qposadr, lay.joint_nq, strict=True):
        parts.append(quat_xyzw_from_wxyz(qpos[a:a + 4]) if n == BALL_NQ else qpos[a:a + 1])
    return np.concatenate(parts) if parts else np.zeros(0)


def mj_velocity_map(q: np.ndarray, lay: MujocoLayout) -> np.ndarray:
    """``S`` with ``v_ours = S qvel``: ``S = blkdiag(R_world_baseᵀ, I₃, P)`` in our rows.

    MuJoCo's free joint stores ``ṗ_world``; we store ``v_lin_base = Rᵀ ṗ_world``; the
    angular part is in the base frame on both sides; ``P`` permutes the other dofs by name
    (a ball joint's three rates are in the child frame on both sides: an identity block).
    S is orthogonal (rotation and permutation blocks), so ``S⁻¹ = Sᵀ``. Power is invariant
    (``τ_mjᵀ qvel = τ_oursᵀ v_ours``), hence ``τ_mj = Sᵀ τ_ours``, ``M_mj = Sᵀ M_ours S``,
    ``J_mj = J_ours S``.
    """
    nv = lay.nv
    S = np.zeros((nv, nv))
    rows = np.arange(nv)
    iv = lay.v_index
    n0 = 0
    if lay.floating:
        n0, d = FREE_FLYER_NV, lay.free_dofadr
        R = matrix_from_quat_xyzw(np.asarray(q, dtype=float)[3:7])
        S[0:3, d:d + 3] = R.T
        S[3:6, d + 3:d + 6] = np.eye(3)
    S[rows[n0:], iv[n0:]] = 1.0
    return S


def velocity_product_term(v: np.ndarray, floating: bool) -> np.ndarray:
    """``a0 = Ṡ qvel`` in our coordinates: ``a_ours = S a_mj + a0``.

    ``v_lin = Rᵀ ṗ`` so ``d/dt v_lin = Ṙᵀ ṗ + Rᵀ p̈``; with ``Ṙ = R [ω]×`` (ω in the base
    frame) ``Ṙᵀ ṗ = −[ω]× Rᵀ ṗ = −ω × v_lin = v_lin × ω``. Every other entry of S is
    constant, so ``a0 = [v_lin × ω, 0, …, 0]`` (zero for a fixed base).
    """
    v = np.asarray(v, dtype=float)
    a0 = np.zeros_like(v)
    if floating:
        a0[0:3] = np.cross(v[0:3], v[3:6])
    return a0


def mj_qvel_from_ours(v: np.ndarray, S: np.ndarray) -> np.ndarray:
    """``qvel = S⁻¹ v_ours = Sᵀ v_ours`` (S orthogonal)."""
    return S.T @ np.asarray(v, dtype=float)


def mj_qacc_from_ours(a: np.ndarray, S: np.ndarray, a0: np.ndarray) -> np.ndarray:
    """``qacc = Sᵀ (a_ours − a0)``, from ``a_ours = S qacc + Ṡ qvel``."""
    return S.T @ (np.asarray(a, dtype=float) - a0)


def ours_acc_from_mj(qacc: np.ndarray, S: np.ndarray, a0: np.ndarray) -> np.ndarray:
    """``a_ours = S qacc + a0``."""
    return S @ qacc + a0


def mj_force_from_ours(tau: np.ndarray, S: np.ndarray) -> np.ndarray:
    """``τ_mj = Sᵀ τ_ours`` (same power in both coordinates)."""
    return S.T @ np.asarray(tau, dtype=float)


def ours_force_from_mj(tau_mj: np.ndarray, S: np.ndarray) -> np.ndarray:
    """``τ_ours = S⁻ᵀ τ_mj = S τ_mj``."""
    return S @ tau_mj


def ours_matrix_from_mj(M_mj: np.ndarray, S: np.ndarray) -> np.ndarray:
    """``M_ours = S⁻ᵀ M_mj S⁻¹ = S M_mj Sᵀ`` (kinetic energy is invariant)."""
    return S @ M_mj @ S.T


def ours_jacobian_from_mj(J_mj: np.ndarray, S: np.ndarray) -> np.ndarray:
    """``J_ours = J_mj S⁻¹ = J_mj Sᵀ`` (same twist from ``J_mj qvel = J_ours v_ours``)."""
    return J_mj @ S.T


def ours_bias_from_mj(
    b_mj: np.ndarray, S: np.ndarray, M_ours: np.ndarray, a0: np.ndarray
) -> np.ndarray:
    """Bias forces in our coordinates from MuJoCo's ``qfrc_bias``.

    ``τ_mj = M_mj qacc + b_mj`` and ``τ_ours = M_ours a_ours + b_ours`` with ``τ_mj = Sᵀ
    τ_ours``, ``a_ours = S qacc + a0`` give ``b_mj = Sᵀ (b_ours + M_ours a0)``, i.e.
    ``b_mj = Sᵀ rnea_ours(q, v, a0)``; so ``b_ours = S b_mj − M_ours a0``.
    """
    return S @ b_mj - M_ours @ a0


__all__ = [
    "MujocoLayout",
    "mj_qpos_from_ours",
    "ours_q_from_mj_qpos",
    "mj_velocity_map",
    "velocity_product_term",
    "mj_qvel_from_ours",
    "mj_qacc_from_ours",
    "ours_acc_from_mj",
    "mj_force_from_ours",
    "ours_force_from_mj",
    "ours_matrix_from_mj",
    "ours_jacobian_from_mj",
    "ours_bias_from_mj",
]
