"""The geometric Jacobian by columns (lecture REMINDER 1, "METHOD 1").

Column of joint i for a point ``p`` (world frame) on a body that joint i moves:

* revolute: ``[z_i × (p − o_i); z_i]``
* prismatic: ``[z_i; 0]``

and zero when joint i is not between the root and the body (tree-aware). The
lecture writes ``z_{i-1}``, ``o_{i-1}`` because in DH frame i-1 carries joint i's
axis; here ``z_i``, ``o_i`` are the joint's own axis and origin in the world.

Floating base, with ``v_base = (Rᵀ ṗ, ω_base)`` in the base frame: a point's
velocity is ``ṗ + ω × (p − p_base) = R v_lin − [p − p_base]× R ω_b``, so the base
columns are ``[[R, −[p − p_base]× R], [0, R]]``.

Ball joint (v = ω in the child frame): three revolute columns, one per child-frame
axis ``z_a = R_child e_a`` through the joint origin (see :mod:`mtr_dyn.kinematics.forward`):
the angular block is ``R_child`` and the linear one ``−[p − o_j]× R_child``.

Rows: linear (m/s) first, then angular (rad/s), both in world axes (Pinocchio's
``LOCAL_WORLD_ALIGNED`` at the point).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from mtr_dyn.compiled import single_state
from mtr_dyn.errors import StateError
from mtr_dyn.kinematics.forward import Kinematics, forward_kinematics_batch
from mtr_dyn.model.robot import Robot
from mtr_dyn.model.rotations import cross, skew
from mtr_dyn.model.state import configuration, real_array, result

Array = NDArray[np.float64]


def point_jacobian_batch(robot: Robot, kin: Kinematics, body: int, point: Array) -> Array:
    """(B, 6, nv) Jacobian of a world point (B, 3) fixed on ``body``."""
    B = point.shape[0]
    J = np.zeros((B, 6, robot.nv))
    if robot.floating_base:
        R0 = kin.R[:, 0]
        J[:, :3, :3] = R0
        J[:, :3, 3:6] = -skew(point - kin.p[:, 0]) @ R0
        J[:, 3:6, 3:6] = R0
    off = robot.base_nv
    joints = robot.joints
    dof_joint = robot.dof_joint() if robot.has_ball else None
    for col in robot.support_dofs(body):
        d = col - off  # the column among the joint dofs
        z = kin.z[:, d]
        if joints[d if dof_joint is None else dof_joint[d]].is_revolute:
            J[:, :3, col] = cross(z, point - kin.o[:, d])
            J[:, 3:, col] = z
        else:
            J[:, :3, col] = z
    return J


def link_point(point: object) -> Array:
    """A point (m) in a link's frame: 3 finite real numbers; StateError otherwise."""
    offset = real_array(point, "point")
    if offset.shape != (3,):
        raise StateError(f"point must be 3 numbers (m, link frame), got shape {offset.shape}")
    return offset


def geometric_jacobian(robot: Robot, q: object, link: str, point: object | None = None) -> Array:
    """Jacobian (6, nv) (or (B, 6, nv)) of a point fixed on ``link``, world frame.

    Args:
        robot: the model.
        q: configuration (nq,) or (B, nq).
        link: name of a URDF link (merged links allowed).
        point: coordinates (m) of the point in the link's frame; default its origin.

    Returns:
        ``J`` with ``[v; ω] = J v``: linear velocity of the point and angular velocity
        of the link, both in world axes.
    """
    if (J := single_state.geometric_jacobian(robot, q, link, point)) is not None:
        return J  # one plain state: one compiled call (mtr_dyn.compiled.single_state)
    qb, single = configuration(robot, q)
    frame = robot.frame(link)
    local = frame.placement[:3, 3].copy()
    if point is not None:
        offset = link_point(point)
        local = local + frame.placement[:3, :3] @ offset
    kin = forward_kinematics_batch(robot, qb)
    Rb = kin.R[:, frame.body]
    p_world = kin.p[:, frame.body] + Rb @ local
    J = point_jacobian_batch(robot, kin, frame.body, p_world)
    inputs = {"q": qb} if point is None else {"q": qb, "point": offset}
    return result(J, single, "geometric_jacobian", robot, **inputs)


def link_jacobians(
    robot: Robot, q: object, links: list[str] | tuple[str, ...] | None = None
) -> Array:
    """Jacobians of several link origins from one forward-kinematics pass.

    Args:
        robot: the model.
        q: configuration (nq,) or (B, nq).
        links: link names; default the frame of every body (``robot.bodies[i].name``).

    Returns:
        (len(links), 6, nv), or (B, len(links), 6, nv): each as
        :func:`geometric_jacobian` at the link origin (world frame, linear rows first).
    """
    qb, single = configuration(robot, q)
    if isinstance(links, str):  # list("hand") would look up "h", "a", "n", "d"
        raise StateError(f"links must be a list of link names, got the string {links!r}")
    names = [b.name for b in robot.bodies] if links is None else list(links)
    frames = [robot.frame(link) for link in names]  # unknown names fail before any work
    kin = forward_kinematics_batch(robot, qb)
    out = np.empty((qb.shape[0], len(names), 6, robot.nv))
    for k, frame in enumerate(frames):
        Rb = kin.R[:, frame.body]
        p_world = kin.p[:, frame.body] + Rb @ frame.placement[:3, 3]
        out[:, k] = point_jacobian_batch(robot, kin, frame.body, p_world)
    return result(out, single, "link_jacobians", robot, q=qb)
