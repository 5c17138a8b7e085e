"""Reduced models: joints locked at a reference configuration (Pinocchio's
``buildReducedModel``).

Locking joint ``j`` at ``q_ref[j]`` makes it a fixed joint: the child body is welded
to its parent at the pose ``T_parent_child = placement_j · A_j(q_ref[j])``, and its
inertia is merged into the nearest body that still moves (rotation ``R I Rᵀ`` and
the parallel-axis theorem, :func:`mtr_dyn.model.inertia.combine`), as the URDF reader does
for fixed joints. Its frames move to that body with their placements at ``q_ref``.
The remaining joints keep their order; the armature of locked joints is dropped.

With the locked rates at zero, the reduced model's D at the kept coordinates is the
principal sub-matrix of the full D at ``q_ref`` (the kinetic energy is the same
function of the kept rates), and its g is the sub-vector of the full g.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import replace

import numpy as np
from numpy.typing import NDArray

from mtr_dyn.model.inertia import combine, rotate_inertia
from mtr_dyn.model.robot import Body, Finding, Frame, Joint, Robot
from mtr_dyn.model.rotations import matrix_from_axis_angle
from mtr_dyn.model.state import configuration

Array = NDArray[np.float64]

__all__ = ["drop_subtrees", "lock_joints"]


def joint_motion(joint: Joint, q: float) -> Array:
    """The joint's motion ``A(q)`` (4, 4): a rotation by ``q`` rad about the axis, or a
    translation by ``q`` m along it, in the joint frame."""
    A = np.eye(4)
    if joint.is_revolute:
        A[:3, :3] = matrix_from_axis_angle(joint.axis, q)
    else:
        A[:3, 3] = joint.axis * q
    return A


def _locked_indices(robot: Robot, joints: Iterable[str]) -> set[int]:
    """Indices of the named joints; UnknownNameError (a KeyError) for a name the robot
    does not have, with the closest names."""
    if isinstance(joints, str):  # one name, not its characters
        joints = [joints]
    return {robot.joint_index(name) for name in joints}


def lock_joints(robot: Robot, joints: Iterable[str], q_ref: object) -> Robot:
    """``robot`` with ``joints`` fixed at their values in ``q_ref`` (like Pinocchio's
    ``buildReducedModel``).

    Args:
        robot: the full model.
        joints: names of the joints to lock (any order; repeats ignored).
        q_ref: one full configuration of ``robot`` (nq,), base block included.

    Returns:
        A robot with the other joints in their order, each locked joint's child body
        merged into its nearest moving ancestor (mass, com, inertia in that body's
        frame), the child's frames moved there with their placements at ``q_ref``, and
        the armature of locked joints dropped. A floating base stays floating.

    Raises:
        UnknownNameError: a name in ``joints`` is not a joint of ``robot``.
        StateError: ``q_ref`` is not one finite configuration of ``robot``.
        ModelError: every joint of a fixed-base robot is locked (nothing would move).
    """
    locked = _locked_indices(robot, joints)
    if not robot.floating_base and robot.n_joints and len(locked) == robot.n_joints:
        # As the URDF reader refuses a fixed-base file without a movable joint: D and
        # every quantity would be empty.
        from mtr_dyn.errors import ModelError

        raise ModelError(
            f"locking all {robot.n_joints} joints of fixed-base robot {robot.name!r} leaves "
            "nothing that moves; keep at least one joint",
            file=robot.source or robot.name,
            element="joints",
        )
    qb, single = configuration(robot, q_ref, "q_ref")
    if not single and qb.shape[0] != 1:
        from mtr_dyn.errors import StateError

        raise StateError(
            f"q_ref of robot {robot.name!r} must be one configuration ({robot.nq},), "
            f"got shape {np.shape(q_ref)}"
        )
    qj = qb[0, robot.base_nq :]
    nb = len(robot.bodies)
    # keeper[b]: the body b is welded to (itself if its joint moves); T[b]: its pose there.
    keeper = list(range(nb))
    T = [np.eye(4) for _ in range(nb)]
    for j, joint in enumerate(robot.joints):
        if j in locked:
            b = joint.child
            keeper[b] = keeper[joint.parent]
            T[b] = T[joint.parent] @ joint.placement @ joint_motion(joint, float(qj[j]))
    kept_bodies = [b for b in range(nb) if keeper[b] == b]
    new_index = {b: i for i, b in enumerate(kept_bodies)}
    bodies = tuple(_merged_body(robot, k, keeper, T) for k in kept_bodies)
    new_joints = []
    for j, joint in enumerate(robot.joints):
        if j in locked:
            continue
        p = joint.parent
        new_joints.append(
            replace(
                joint,
                parent=new_index[keeper[p]],
                child=new_index[joint.child],
                placement=T[p] @ joint.placement,
            )
        )
    frames = tuple(
        Frame(f.name, new_index[keeper[f.body]], T[f.body] @ f.placement) for f in robot.frames
    )
    kept_dofs = list(range(robot.base_nv)) + [
        robot.base_nv + j for j in range(robot.n_joints) if j not in locked
    ]
    findings = robot.findings
    if locked:
        names = [robot.joints[j].name for j in sorted(locked)]
        findings = findings + (
            Finding(
                "joints_locked",
                None,
                f"{len(names)} joints locked at q_ref and their bodies merged: " + ", ".join(names),
            ),
        )
    return robot.replace(
        bodies=bodies,
        joints=tuple(new_joints),
        frames=frames,
        armature=np.asarray(robot.armature)[kept_dofs],
        findings=findings,
    )


def _merged_body(robot: Robot, k: int, keeper: list[int], T: list[Array]) -> Body:
    """Body ``k`` with every body welded to it merged in (its own frame's axes)."""
    members = [b for b in range(len(robot.bodies)) if keeper[b] == k]
    if members == [k]:
        return robot.bodies[k]
    parts = []
    links: list[str] = []
    for b in members:
        body = robot.bodies[b]
        R, p = T[b][:3, :3], T[b][:3, 3]
        parts.append((body.mass, R @ body.com + p, rotate_inertia(R, body.inertia)))
        links += list(body.links) or [body.name]
    mass, com, inertia = combine(parts)
    own = robot.bodies[k]
    return Body(own.name, mass, com, inertia, tuple(dict.fromkeys(links)))


def drop_subtrees(robot: Robot, joints: Iterable[str]) -> Robot:
    """``robot`` without ``joints`` and everything below them: their child bodies, the
    bodies further down, and the frames on those bodies are removed, not merged (what
    example-robot-data's TalosLegsLoader does when it rebuilds a model from the first
    joints). The remaining joints keep their order and armature.

    Raises:
        UnknownNameError: a name in ``joints`` is not a joint of ``robot``.
        ModelError: nothing would move (every joint of a fixed-base robot dropped).
    """
    dropped = _locked_indices(robot, joints)
    nb = len(robot.bodies)
    alive = [True] * nb
    for j, joint in enumerate(robot.joints):  # parents come first: one pass suffices
        if j in dropped or not alive[joint.parent]:
            alive[joint.child] = False
    kept_joints = [j for j, joint in enumerate(robot.joints) if alive[joint.child]]
    if not robot.floating_base and robot.n_joints and not kept_joints:
        from mtr_dyn.errors import ModelError

        raise ModelError(
            f"dropping {sorted(robot.joints[j].name for j in dropped)} from fixed-base robot "
            f"{robot.name!r} leaves nothing that moves",
            file=robot.source or robot.name,
            element="joints",
        )
    new_index = {b: i for i, b in enumerate(b for b in range(nb) if alive[b])}
    new_joints = tuple(
        replace(
            robot.joints[j],
            parent=new_index[robot.joints[j].parent],
            child=new_index[robot.joints[j].child],
        )
        for j in kept_joints
    )
    kept_dofs = list(range(robot.base_nv)) + [robot.base_nv + j for j in kept_joints]
    removed = [robot.joints[j].name for j in range(robot.n_joints) if j not in kept_joints]
    findings = robot.findings
    if removed:
        findings = findings + (
            Finding(
                "subtrees_dropped",
                None,
                f"{len(removed)} joints and the bodies below them removed (not merged): "
                + ", ".join(removed),
            ),
        )
    return robot.replace(
        bodies=tuple(robot.bodies[b] for b in range(nb) if alive[b]),
        joints=new_joints,
        frames=tuple(
            Frame(f.name, new_index[f.body], f.placement) for f in robot.frames if alive[f.body]
        ),
        armature=np.asarray(robot.armature)[kept_dofs],
        findings=findings,
    )
