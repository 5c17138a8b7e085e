"""Statics: joint torques that balance a wrench at a tool point (REMINDERs 7, 8).

Wrench ``F = [f; n]`` (N, N m): force and moment about the tool point, world frame.
Two independent routes, which must agree (ERRATA 10):

* duality, ``τ = Jᵀ F`` with the geometric Jacobian of the same point
  (:func:`joint_torques_from_wrench`);
* the backward force/moment recursion (:func:`static_recursion`), which uses only
  the joints' local transforms ``ⁱT_{i+1}`` (not the Jacobian, not
  :mod:`mtr_dyn.kinematics.forward`).

Floating base: the base entries of τ are the wrench transmitted to the base, in the
base frame and about its origin, ``[Rᵀ f; Rᵀ (n + (p − p_base) × f)]``, which is what
``Jᵀ F`` gives with the quasi-velocity base columns of :mod:`mtr_dyn.kinematics.jacobian`.
A ball joint's three entries are the moment about its origin in the child frame,
``ⁱnᵢ`` itself (its columns are the child frame's axes).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from mtr_dyn.errors import StateError
from mtr_dyn.kinematics.jacobian import geometric_jacobian, link_point
from mtr_dyn.model.robot import Robot
from mtr_dyn.model.rotations import cross, matrix_from_axis_angle, matrix_from_quaternion
from mtr_dyn.model.state import configuration, real_array, result

Array = NDArray[np.float64]


def _wrench(robot: Robot, wrench: object, batch: int) -> Array:
    W = real_array(wrench, "wrench", robot)
    if W.shape not in ((6,), (batch, 6)) and not (W.ndim == 2 and W.shape == (1, 6)):
        raise StateError(f"wrench has shape {W.shape}; expected (6,) or ({batch}, 6)")
    return np.broadcast_to(W.reshape(-1, 6), (batch, 6))


def joint_torques_from_wrench(
    robot: Robot, q: object, link: str, wrench: object, point: object | None = None
) -> Array:
    """``τ = Jᵀ F`` (nv,) or (B, nv) (REMINDER 7, velocity-force duality).

    Args:
        robot: the model.
        q: configuration (nq,) or (B, nq).
        link: the link the wrench acts on.
        wrench: ``[f; n]`` (6,) or (B, 6), world frame, moment about the point.
        point: the point (m) in the link's frame; default the link origin.
    """
    qb, single = configuration(robot, q)
    W = _wrench(robot, wrench, qb.shape[0])
    J = geometric_jacobian(robot, qb, link, point)
    tau = np.einsum("bri,br->bi", J, W)
    return result(tau, single, "joint_torques_from_wrench", robot, q=qb, wrench=W)


def _local_transform(robot: Robot, j: int, qj: Array) -> Array:
    """(B, 4, 4) ``T_parent_child`` of joint j: placement, then the joint motion.

    ``qj``: (B,) the joint's coordinate, or (B, 4) the quaternion of a ball joint.
    """
    joint = robot.joints[j]
    B = qj.shape[0]
    M = np.zeros((B, 4, 4))
    M[:, 3, 3] = 1.0
    if joint.is_ball:
        M[:, :3, :3] = matrix_from_quaternion(qj)
    elif joint.is_revolute:
        M[:, :3, :3] = matrix_from_axis_angle(joint.axis, qj)
    else:
        M[:, :3, :3] = np.eye(3)
        M[:, :3, 3] = joint.axis[None, :] * qj[:, None]
    return joint.placement @ M


def static_recursion(
    robot: Robot, q: object, link: str, wrench: object, point: object | None = None
) -> Array:
    """Joint torques by the backward force/moment recursion (REMINDER 8), (nv,) or (B, nv).

    In the frame of each body i on the path from the tool body to the root (the
    body frame is the joint frame after the motion, so its origin lies on joint i's
    axis for a revolute joint):

    * tool: ``ⁿf = ⁿR_w f``, ``ⁿnₙ = ⁿR_w n + ⁿP_tool × ⁿf`` (ERRATA 10);
    * ``τ_i = ⁱnᵢᵀ ⁱz_i`` (revolute) or ``ⁱfᵀ ⁱz_i`` (prismatic), ``ⁱz_i`` = the
      joint axis;
    * to the parent p: ``ᵖf = ᵖRᵢ ⁱf``, ``ᵖn_p = ᵖRᵢ ⁱnᵢ + ᵖPᵢ × ᵖf``.

    Joints off the path get 0. Arguments as :func:`joint_torques_from_wrench`.
    """
    qb, single = configuration(robot, q)
    B = qb.shape[0]
    W = _wrench(robot, wrench, B)
    frame = robot.frame(link)
    offset = None if point is None else link_point(point)
    path = robot.support(frame.body)
    local = {}
    for j in path:
        s = robot.q_index(j)
        qj = qb[:, s : s + 4] if robot.joints[j].is_ball else qb[:, s]
        local[j] = _local_transform(robot, j, qj)
    # World rotation of the tool body (to bring the world wrench into its frame).
    R_wb = np.broadcast_to(np.eye(3), (B, 3, 3)).copy()
    if robot.floating_base:
        R_wb = matrix_from_quaternion(qb[:, 3:7])
    for j in path:
        R_wb = R_wb @ local[j][:, :3, :3]
    P_tool = np.broadcast_to(frame.placement[:3, 3], (B, 3)).copy()
    if offset is not None:
        P_tool = P_tool + frame.placement[:3, :3] @ offset
    Rt = np.swapaxes(R_wb, -1, -2)
    f = np.einsum("bij,bj->bi", Rt, W[:, :3])
    n = np.einsum("bij,bj->bi", Rt, W[:, 3:]) + cross(P_tool, f)
    tau = np.zeros((B, robot.nv))
    for j in reversed(path):
        joint = robot.joints[j]
        if joint.is_ball:
            tau[:, robot.v_index(j) : robot.v_index(j) + 3] = n
        else:
            tau[:, robot.v_index(j)] = (n if joint.is_revolute else f) @ joint.axis
        R, P = local[j][:, :3, :3], local[j][:, :3, 3]
        f = np.einsum("bij,bj->bi", R, f)
        n = np.einsum("bij,bj->bi", R, n) + cross(P, f)
    if robot.floating_base:
        tau[:, :3] = f
        tau[:, 3:6] = n
    return result(tau, single, "static_recursion", robot, q=qb, wrench=W)
