"""The maps between the mtr_dyn layout and iDynTree's ``KinDynComputations`` (BODY_FIXED).

Part of :mod:`mtr_dyn.engines.conventions.common`, which gives every name below as
``conventions.<name>`` (the layout they map to is described in its docstring); a file of
its own so that each stays readable.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from mtr_dyn.engines.conventions.common import FREE_FLYER_NV
from mtr_dyn.engines.conventions.joints import matrix_from_quat_xyzw

__all__ = [
    "IDynTreeLayout",
    "twist_adjoint",
    "inverse_transform",
    "idyntree_world_base_transform",
    "idyntree_from_ours_vector",
    "ours_from_idyntree_vector",
    "ours_force_from_idyntree",
    "idyntree_force_from_ours",
    "ours_from_idyntree_matrix",
    "ours_from_idyntree_jacobian",
]


# --------------------------------------------------------------------------------------
# iDynTree
# --------------------------------------------------------------------------------------
@dataclass(frozen=True)
class IDynTreeLayout:
    """Where each of our coordinates sits in iDynTree's free-floating vectors.

    iDynTree's velocity is always ``ν = [base twist (6), joint rates (ndofs)]``; with
    ``BODY_FIXED_REPRESENTATION`` the base twist is ``[R_wbᵀ ṗ_b, ω_b]`` of its base link
    ``b``: ours when ``b`` is our root link (``Ad_root`` the identity). A massless root
    link welded to one other link becomes an *additional frame* of that link in
    iDynTree's URDF parser; ``b`` is then the link carrying it and ``Ad_root =
    Ad(b_H_root)`` maps our base twist to ``b``'s.

    Attributes:
        floating: our base is free (else iDynTree's base is held at rest).
        joint_names: our 1-dof joints, in our order.
        dof: iDynTree DOF offset (``getDOFsOffset``) of each joint of ``joint_names``.
        ndofs: iDynTree's ``getNrOfDOFs``.
        Ad_root: 6 x 6 constant adjoint ``ν_b = Ad_root v_root`` (linear rows first);
            None when the root is iDynTree's base (the identity: no product computed).
    """

    floating: bool
    joint_names: tuple[str, ...]
    dof: tuple[int, ...]
    ndofs: int
    Ad_root: np.ndarray | None = None

    @property
    def nv(self) -> int:
        """Our nv."""
        return (FREE_FLYER_NV if self.floating else 0) + len(self.joint_names)

    @property
    def v_index(self) -> np.ndarray:
        """``iv`` with ``v_ours[k] ↔ ν_idt[iv[k]]`` (the base block then goes through
        ``Ad_root``); for a fixed base only the joint entries ``6 + dof``."""
        base = list(range(FREE_FLYER_NV)) if self.floating else []
        return np.array(base + [FREE_FLYER_NV + d for d in self.dof], dtype=int)


def twist_adjoint(R: np.ndarray, p: np.ndarray) -> np.ndarray:
    """``Ad_H`` of ``H = (R, p) = a_H_b`` for twists with LINEAR rows first:
    ``ν_a = Ad_H ν_b`` with ``Ad_H = [[R, [p]× R], [0, R]]`` (body-fixed twists of two
    rigidly attached frames, ``p`` the origin of b in a: ``ω_a = R ω_b`` and the origin of
    a moves with ``v_a = R v_b + ω_a × (−p) = R v_b + [p]× R ω_b``)."""
    R, p = np.asarray(R, dtype=float), np.asarray(p, dtype=float)
    px = np.array([[0.0, -p[2], p[1]], [p[2], 0.0, -p[0]], [-p[1], p[0], 0.0]])
    Ad = np.zeros((6, 6))
    Ad[:3, :3], Ad[:3, 3:], Ad[3:, 3:] = R, px @ R, R
    return Ad


def inverse_transform(H: np.ndarray) -> np.ndarray:
    """``H⁻¹ = [[Rᵀ, −Rᵀ p], [0, 1]]`` of a 4 x 4 rigid transform."""
    R, p = np.asarray(H, dtype=float)[:3, :3], np.asarray(H, dtype=float)[:3, 3]
    out = np.eye(4)
    out[:3, :3], out[:3, 3] = R.T, -R.T @ p
    return out


def idyntree_world_base_transform(
    q_base: np.ndarray | None, H_base_in_root: np.ndarray
) -> np.ndarray:
    """4 x 4 ``world_H_b`` that iDynTree's ``setRobotState`` takes, from our base pose.

    Ours: ``q_base = [p_world, (qx, qy, qz, qw)]`` of the root link (None: a fixed base
    at the world origin). iDynTree takes a homogeneous transform, so the quaternion
    becomes ``R_world_root`` (:func:`matrix_from_quat_xyzw`). ``H_base_in_root`` is
    ``root_H_b = (b_H_root)⁻¹`` (identity when the root is iDynTree's base link), so
    ``world_H_b = world_H_root · root_H_b``.
    """
    if q_base is None:
        return np.array(H_base_in_root, dtype=float)
    H_wr = np.eye(4)
    H_wr[:3, :3] = matrix_from_quat_xyzw(q_base[3:7])
    H_wr[:3, 3] = q_base[:3]
    return H_wr @ H_base_in_root


def idyntree_from_ours_vector(x: np.ndarray, lay: IDynTreeLayout) -> np.ndarray:
    """Our velocity or acceleration (nv) -> iDynTree's ``ν`` or ``ν̇`` (6 + ndofs).

    ``ν_b = Ad_root v_root``: Ad_root is constant, so accelerations map the same way (no
    velocity-product term). A fixed base gets a zero base twist and acceleration.
    """
    x = np.asarray(x, dtype=float)
    out = np.zeros(FREE_FLYER_NV + lay.ndofs)
    n0 = FREE_FLYER_NV if lay.floating else 0
    if lay.floating:
        base = x[:FREE_FLYER_NV]
        out[:FREE_FLYER_NV] = base if lay.Ad_root is None else lay.Ad_root @ base
    out[lay.v_index[n0:]] = x[n0:]
    return out


def ours_from_idyntree_vector(x_idt: np.ndarray, lay: IDynTreeLayout) -> np.ndarray:
    """Inverse of :func:`idyntree_from_ours_vector` (velocities, accelerations)."""
    x_idt = np.asarray(x_idt, dtype=float)
    out = x_idt[lay.v_index]
    if lay.floating and lay.Ad_root is not None:
        out[:FREE_FLYER_NV] = np.linalg.solve(lay.Ad_root, x_idt[:FREE_FLYER_NV])
    return out


def ours_force_from_idyntree(tau_idt: np.ndarray, lay: IDynTreeLayout) -> np.ndarray:
    """iDynTree generalised force (6 + ndofs) -> ours: ``τ_ours = Pᵀ τ_idt`` where
    ``ν_idt = P v_ours`` (same power); the base part is ``Ad_rootᵀ τ_b``. A fixed base
    keeps only the joint torques."""
    tau_idt = np.asarray(tau_idt, dtype=float)
    out = tau_idt[lay.v_index]
    if lay.floating and lay.Ad_root is not None:
        out[:FREE_FLYER_NV] = lay.Ad_root.T @ tau_idt[:FREE_FLYER_NV]
    return out


def idyntree_force_from_ours(tau: np.ndarray, lay: IDynTreeLayout) -> np.ndarray:
    """Inverse of :func:`ours_force_from_idyntree` for a floating base: ``τ_b =
    Ad_root⁻ᵀ τ_root`` (the base wrench on iDynTree's base link, in its frame)."""
    tau = np.asarray(tau, dtype=float)
    out = np.zeros(FREE_FLYER_NV + lay.ndofs)
    n0 = FREE_FLYER_NV if lay.floating else 0
    if lay.floating:
        base = tau[:FREE_FLYER_NV]
        out[:FREE_FLYER_NV] = base if lay.Ad_root is None else np.linalg.solve(lay.Ad_root.T,
                                                                                base)
    out[lay.v_index[n0:]] = tau[n0:]
    return out


def ours_from_idyntree_matrix(A_idt: np.ndarray, lay: IDynTreeLayout) -> np.ndarray:
    """(6 + ndofs)² iDynTree matrix (M) -> ours: ``Pᵀ A P`` (kinetic energy invariant);
    for a fixed base the joint block ``A[6:, 6:]`` permuted by name."""
    iv = lay.v_index
    A = np.asarray(A_idt, dtype=float)[np.ix_(iv, iv)]
    if lay.floating and lay.Ad_root is not None:
        n = FREE_FLYER_NV
        A[:n, :] = lay.Ad_root.T @ A[:n, :]
        A[:, :n] = A[:, :n] @ lay.Ad_root
    return A


def ours_from_idyntree_jacobian(
    J_idt: np.ndarray, R_world_frame: np.ndarray, lay: IDynTreeLayout
) -> np.ndarray:
    """6 x (6 + ndofs) body-fixed frame Jacobian -> ours (6 x nv).

    ``BODY_FIXED_REPRESENTATION`` gives the frame's twist ``[R_wfᵀ ṗ_f, R_wfᵀ ω]``
    (linear rows first, the frame's own axes, its origin); ours is world-aligned at the
    same origin: rows ``blkdiag(R_wf, R_wf) J``. Columns: ``J P`` (base through
    ``Ad_root``, joints by name).
    """
    R = np.asarray(R_world_frame, dtype=float)
    J = np.asarray(J_idt, dtype=float)[:, lay.v_index]
    J = np.vstack([R @ J[:3], R @ J[3:]])
    if lay.floating and lay.Ad_root is not None:
        J[:, :FREE_FLYER_NV] = J[:, :FREE_FLYER_NV] @ lay.Ad_root
    return J
