"""Forward kinematics in the world frame (lecture REMINDER 1's ``o_i``, ``z_i``).

For joint j with parent body p: the joint frame is ``T_world_p · placement_j``;
its origin is ``o_j`` and its axis ``z_j = R_world_jf · axis_j`` (world frame).
Revolute: the child turns by ``q_j`` about ``z_j`` through ``o_j``. Prismatic: the
child slides by ``q_j`` (m) along ``z_j``. URDF's joint axis plays the role of the
lecture's ``z_{i-1}`` (in DH, joint i turns about the z axis of frame i-1).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from .model import Robot
from .rotations import matrix_from_quaternion
from .state import configuration, unbatch

Array = NDArray[np.float64]


@dataclass(frozen=True)
class Kinematics:
    """World-frame poses of every body and joint for a batch of B configurations.

    Attributes:
        R: (B, nb, 3, 3) ``R_world_body``.
        p: (B, nb, 3) body frame origins (m), world frame.
        z: (B, nj, 3) joint axes (unit), world frame.
        o: (B, nj, 3) joint origins (m), world frame.
        com: (B, nb, 3) body centres of mass (m), world frame.
    """

    R: Array
    p: Array
    z: Array
    o: Array
    com: Array


def _axis_rotation(axis: Array, angle: Array) -> Array:
    """Rodrigues for one fixed unit axis and a batch of angles: (B,) -> (B, 3, 3)."""
    K = np.array([[0.0, -axis[2], axis[1]], [axis[2], 0.0, -axis[0]], [-axis[1], axis[0], 0.0]])
    s = np.sin(angle)[:, None, None]
    c = np.cos(angle)[:, None, None]
    return np.eye(3) + s * K + (1.0 - c) * (K @ K)


def forward_kinematics_batch(robot: Robot, q: Array) -> Kinematics:
    """Kinematics of a validated (B, nq) batch (see :func:`mtr_dyn.state.configuration`)."""
    B = q.shape[0]
    nb, nj = len(robot.bodies), robot.n_joints
    R = np.empty((B, nb, 3, 3))
    p = np.empty((B, nb, 3))
    z = np.empty((B, nj, 3))
    o = np.empty((B, nj, 3))
    if robot.floating_base:
        p[:, 0] = q[:, 0:3]
        R[:, 0] = matrix_from_quaternion(q[:, 3:7])
    else:
        p[:, 0] = 0.0
        R[:, 0] = np.eye(3)
    off = robot.base_nq
    for j, joint in enumerate(robot.joints):
        par, ch = joint.parent, joint.child
        Rp = R[:, par]
        R_jf = Rp @ joint.placement[:3, :3]
        o[:, j] = p[:, par] + Rp @ joint.placement[:3, 3]
        z[:, j] = R_jf @ joint.axis
        qj = q[:, off + j]
        if joint.is_revolute:
            R[:, ch] = R_jf @ _axis_rotation(joint.axis, qj)
            p[:, ch] = o[:, j]
        else:
            R[:, ch] = R_jf
            p[:, ch] = o[:, j] + z[:, j] * qj[:, None]
    coms = np.stack([b.com for b in robot.bodies])  # (nb, 3) body frame
    com = p + np.einsum("bnij,nj->bni", R, coms)
    return Kinematics(R, p, z, o, com)


def forward_kinematics(robot: Robot, q: object) -> Kinematics:
    """Forward kinematics of q (nq,) or (B, nq); arrays always carry the batch axis."""
    qb, _ = configuration(robot, q)
    return forward_kinematics_batch(robot, qb)


def frame_pose_batch(robot: Robot, kin: Kinematics, link: str) -> Array:
    """(B, 4, 4) world pose of a named link frame from computed kinematics."""
    frame = robot.frame(link)
    B = kin.R.shape[0]
    T = np.zeros((B, 4, 4))
    Rb = kin.R[:, frame.body]
    T[:, :3, :3] = Rb @ frame.placement[:3, :3]
    T[:, :3, 3] = kin.p[:, frame.body] + Rb @ frame.placement[:3, 3]
    T[:, 3, 3] = 1.0
    return T


def link_pose(robot: Robot, q: object, link: str) -> Array:
    """``T_world_link`` (4, 4), or (B, 4, 4) for a batch; translation in m."""
    qb, single = configuration(robot, q)
    return unbatch(frame_pose_batch(robot, forward_kinematics_batch(robot, qb), link), single)


def com_positions(robot: Robot, q: object) -> Array:
    """World-frame centre of mass of every body (nb, 3), or (B, nb, 3)."""
    qb, single = configuration(robot, q)
    return unbatch(forward_kinematics_batch(robot, qb).com, single)
