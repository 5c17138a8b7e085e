"""Forward kinematics in the world frame (lecture REMINDER 1's ``o_i``, ``z_i``).

For joint j with parent body p: the joint frame is ``T_world_p · placement_j``;
its origin is ``o_j`` and its axis ``z_j = R_world_jf · axis_j`` (world frame).
Revolute: the child turns by ``q_j`` about ``z_j`` through ``o_j``. Prismatic: the
child slides by ``q_j`` (m) along ``z_j``. URDF's joint axis plays the role of the
lecture's ``z_{i-1}`` (in DH, joint i turns about the z axis of frame i-1).

Ball joint (q a unit quaternion, v = ω in the child frame): the child turns by
``R(quat)`` about the joint origin, ``T_child = T_parent · placement · [R(quat), 0]``.
Its three entries of v are revolute columns about the child frame's own axes
``z_a = R_child e_a`` through ``o_j = p_child`` (``Σ_a z_a v_a = R_child ω``): the
rotational half of the floating base's columns, at a joint of the tree.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from mtr_dyn.compiled.layout import KinematicConstants, layout
from mtr_dyn.model.robot import Robot
from mtr_dyn.model.rotations import matrix_from_quaternion
from mtr_dyn.model.state import configuration, finite_result, result

Array = NDArray[np.float64]


@dataclass(frozen=True)
class Kinematics:
    """World-frame poses of every body and joint for a batch of B configurations.

    Attributes:
        R: (B, nb, 3, 3) ``R_world_body``.
        p: (B, nb, 3) body frame origins (m), world frame.
        z: (B, nd, 3) axis (unit) of every joint entry of v (nd = nv − base_nv; a
            1-dof joint has one, a ball joint three: its child frame's axes), world.
        o: (B, nd, 3) origin (m) of the same columns, world frame. Without ball
            joints nd = nj and column j is joint j.
        com: (B, nb, 3) body centres of mass (m), world frame.
    """

    R: Array
    p: Array
    z: Array
    o: Array
    com: Array


def forward_kinematics_batch(robot: Robot, q: Array) -> Kinematics:
    """Kinematics of a validated (B, nq) batch (see :func:`mtr_dyn.model.state.configuration`).

    Homogeneous transforms ``T_child = T_parent A_j(q_j)``, one batched 4 x 4 product
    per joint; then ``z_j = R_child axis_j`` (a rotation about the axis leaves it
    fixed, so this is ``R_jf axis_j``) and ``o_j = p_child − z_j q_j`` for a prismatic
    joint, ``o_j = p_child`` for a revolute one.
    """
    k = layout(robot).kinematics
    B = q.shape[0]
    nb, nj = len(robot.bodies), robot.n_joints
    T = np.empty((B, nb, 4, 4))
    if robot.floating_base:
        T[:, 0, :3, :3] = matrix_from_quaternion(q[:, 3:7])
        T[:, 0, :3, 3] = q[:, 0:3]
        T[:, 0, 3, :3] = 0.0
        T[:, 0, 3, 3] = 1.0
    else:
        T[:, 0] = np.eye(4)
    if nj:
        # A ball joint's C1..C3 are 0 (zero axis): its entry of qj only multiplies zeros.
        qj = q[:, k.qcol] if robot.has_ball else q[:, robot.base_nq :]
        A = k.C[0] + np.sin(qj)[:, :, None, None] * k.C[1]
        A += (1.0 - np.cos(qj))[:, :, None, None] * k.C[2]
        A += qj[:, :, None, None] * k.C[3]
        if k.ball.size:
            # T_parent_child = placement · [R(quat), 0] for a ball joint.
            Rq = matrix_from_quaternion(q[:, k.ball_q])  # (B, n_ball, 3, 3)
            A[:, k.ball, :3, :3] = k.C[0][k.ball, :3, :3] @ Rq
        for j, par in enumerate(k.parents):
            np.matmul(T[:, par], A[:, j], out=T[:, j + 1])
    R = T[:, :, :3, :3]
    p = T[:, :, :3, 3]
    z = (R[:, 1:] @ k.axes[:, :, None])[..., 0]
    o = p[:, 1:] - z * (qj * k.prismatic)[:, :, None] if nj else np.empty((B, 0, 3))
    if k.ball.size:
        z, o = _dof_columns(robot, k, R, p, z, o)
    com = p + (R @ k.coms[:, :, None])[..., 0]
    return Kinematics(np.ascontiguousarray(R), np.ascontiguousarray(p), z, o, com)


def _dof_columns(
    robot: Robot, k: KinematicConstants, R: Array, p: Array, z: Array, o: Array
) -> tuple[Array, Array]:
    """Per-joint axes and origins (B, nj, 3) spread to one per joint dof (B, nd, 3):
    a ball's three columns are its child frame's axes ``R_child e_a`` at ``p_child``."""
    B, nd = R.shape[0], robot.nv - robot.base_nv
    zc = np.empty((B, nd, 3))
    oc = np.empty((B, nd, 3))
    zc[:, k.one_col] = z[:, k.one_dof]
    oc[:, k.one_col] = o[:, k.one_dof]
    child = k.ball + 1
    for a in range(3):
        zc[:, k.ball_col + a] = R[:, child][..., a]
        oc[:, k.ball_col + a] = p[:, child]
    return zc, oc


def forward_kinematics(robot: Robot, q: object) -> Kinematics:
    """Forward kinematics of q (nq,) or (B, nq); arrays always carry the batch axis."""
    qb, _ = configuration(robot, q)
    kin = forward_kinematics_batch(robot, qb)
    # R and z are products of rotations: they turn nan only through an inf in p.
    for part in (kin.p, kin.com, kin.o):
        finite_result(part, "forward_kinematics", robot, q=qb)
    return kin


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
    T = frame_pose_batch(robot, forward_kinematics_batch(robot, qb), link)
    return result(T, single, "link_pose", robot, q=qb)


def com_positions(robot: Robot, q: object) -> Array:
    """World-frame centre of mass of every body (nb, 3), or (B, nb, 3)."""
    qb, single = configuration(robot, q)
    com = forward_kinematics_batch(robot, qb).com
    return result(com, single, "com_positions", robot, q=qb)
