"""Pinocchio's layout (:class:`PinocchioLayout`) and the maps between it and ours:
q ``[p, qx, qy, qz, qw, joints]``, v ``[v_lin_base, ω_base, joints]`` (our base
convention), joints at ``idx_q``/``idx_v``, continuous joints as ``(cos θ, sin θ)``.
See :mod:`mtr_dyn.engines.conventions`.
"""

from __future__ import annotations

from collections.abc import Callable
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
    cos_sin_from_angle,
    matrix_from_quat_xyzw,
    quat_xyzw_from_matrix,
)


@dataclass(frozen=True)
class PinocchioLayout(JointSizes):
    """Where each of our joints sits in Pinocchio's q and v.

    Attributes:
        floating: whether joint 1 is a free flyer.
        idx_q, idx_v: first index in Pinocchio's q and v of each joint of ``joint_names``
            (a joint's own ``idx_q``/``idx_v``, or its part's offset inside a composite).
        continuous: per joint, True when Pinocchio stores it as ``(cos θ, sin θ)``.
        nq, nv: Pinocchio's ``model.nq``, ``model.nv``.
        ball: per joint, True for a spherical joint (q 4 entries (x, y, z, w), v 3 in the
            child frame, the same as ours); empty means no ball joints.
    """

    floating: bool
    joint_names: tuple[str, ...]
    idx_q: tuple[int, ...]
    idx_v: tuple[int, ...]
    continuous: tuple[bool, ...]
    nq: int
    nv: int
    ball: tuple[bool, ...] = ()

    @property
    def v_index(self) -> np.ndarray:
        """``iv`` with ``v_ours[k] == v_pin[iv[k]]`` (so ``M_ours = M_pin[iv][:, iv]``)."""
        base = list(range(FREE_FLYER_NV)) if self.floating else []
        return np.array(base + expand(self.idx_v, self.joint_nv), dtype=int)


def pin_root_pose_from_ours(
    p_world: np.ndarray, R_world_base: np.ndarray, R_root: np.ndarray, p_root: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Free-flyer pose in Pinocchio's q when the root joint has a placement ``(R_root, p_root)``.

    Pinocchio places the base at ``T_root · T_joint(q)`` (the body sits at the joint frame),
    so ``R_world_base = R_root R_q`` and ``p_world = p_root + R_root p_q``: invert for
    ``(p_q, R_q)``. Built by ``buildModelFromUrdf`` directly the placement is the identity;
    some loaders rotate it. Base-frame velocities are unaffected (joint frame = base frame).
    """
    R_q = R_root.T @ R_world_base
    p_q = R_root.T @ (np.asarray(p_world) - p_root)
    return p_q, R_q


def pin_q_from_ours(
    q: np.ndarray, lay: PinocchioLayout, R_root: np.ndarray | None = None,
    p_root: np.ndarray | None = None, *, cos_sin: Callable[[float], np.ndarray] | None = None,
) -> np.ndarray:
    """Our q -> Pinocchio q: base pose (through the root placement), joints by ``idx_q``,
    continuous joints as ``(cos θ, sin θ)`` (``cos_sin``; None: :func:`cos_sin_from_angle`)."""
    q = np.asarray(q, dtype=float)
    q_pin = np.zeros(lay.nq)
    n0 = 0
    if lay.floating:
        n0 = FREE_FLYER_NQ
        quat = q[3:7] / np.linalg.norm(q[3:7])
        if R_root is None:
            q_pin[:3], q_pin[3:7] = q[:3], quat
        else:
            p_q, R_q = pin_root_pose_from_ours(q[:3], matrix_from_quat_xyzw(quat), R_root,
                                               p_root)
            q_pin[:3], q_pin[3:7] = p_q, quat_xyzw_from_matrix(R_q)
    k = n0
    for iq, cont, n in zip(lay.idx_q, lay.continuous, lay.joint_nq, strict=True):
        if cont:
            q_pin[iq:iq + 2] = (cos_sin or cos_sin_from_angle)(q[k])
        elif n == BALL_NQ:
            # Pinocchio's spherical joint stores (x, y, z, w), as we do: normalise only.
            q_pin[iq:iq + 4] = q[k:k + 4] / np.linalg.norm(q[k:k + 4])
        else:
            q_pin[iq] = q[k]
        k += n
    return q_pin


def ours_from_pin_vector(x_pin: np.ndarray, lay: PinocchioLayout) -> np.ndarray:
    """A v-sized Pinocchio vector (velocity, acceleration, force) in our order."""
    return np.asarray(x_pin)[lay.v_index]


def pin_from_ours_vector(x: np.ndarray, lay: PinocchioLayout) -> np.ndarray:
    """Inverse of :func:`ours_from_pin_vector` (the base block is shared, see module doc)."""
    out = np.zeros(lay.nv)
    out[lay.v_index] = x
    return out


def ours_from_pin_matrix(A_pin: np.ndarray, lay: PinocchioLayout) -> np.ndarray:
    """An nv x nv Pinocchio matrix (M, C) in our order: ``A[iv][:, iv]``."""
    iv = lay.v_index
    return np.asarray(A_pin)[np.ix_(iv, iv)]


def ours_from_pin_jacobian(J_pin: np.ndarray, lay: PinocchioLayout) -> np.ndarray:
    """A 6 x nv Pinocchio Jacobian with columns in our order."""
    # eigenpy hands a 6 x 1 matrix back as a vector: restore the column axis.
    return np.asarray(J_pin).reshape(6, -1)[:, lay.v_index]


__all__ = [
    "PinocchioLayout",
    "pin_root_pose_from_ours",
    "pin_q_from_ours",
    "ours_from_pin_vector",
    "pin_from_ours_vector",
    "ours_from_pin_matrix",
    "ours_from_pin_jacobian",
]
