"""Our trees rebuilt in Pinocchio directly (``JointModelSpherical``, ``addJoint``,
``appendBodyToJoint``), body by body with the same numbers: no URDF in between.

Pinocchio's spherical joint has our layout: q the quaternion (x, y, z, w) of the
child in the joint frame, v the angular velocity in the child frame (local), so no
map of q or v is needed.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from mtr_dyn.model.robot import Robot

# Two independent float64 implementations of the same sums on O(1) numbers (masses
# 0.5-3 kg, lengths ≤ 1 m, ≤ 8 bodies): round-off ~1e-14; the issue asks for 1e-10.
PIN_RTOL = 1e-10


def pinocchio_model(robot: Robot) -> tuple[Any, dict[int, int]]:
    """``(pinocchio.Model, {our body index: Pinocchio joint id})`` for ``robot``;
    skips the test when Pinocchio is not installed."""
    pin = pytest.importorskip("pinocchio")
    model = pin.Model()
    model.gravity.linear = np.array(robot.gravity)
    root = 0
    if robot.floating_base:
        b0 = robot.bodies[0]
        root = model.addJoint(0, pin.JointModelFreeFlyer(), pin.SE3.Identity(), "root")
        model.appendBodyToJoint(root, pin.Inertia(b0.mass, b0.com, b0.inertia), pin.SE3.Identity())
    joint_id = {0: root}  # our body index -> Pinocchio joint id
    for joint in robot.joints:
        if joint.is_ball:
            jm = pin.JointModelSpherical()
        elif joint.kind == "prismatic":
            jm = pin.JointModelPrismaticUnaligned(joint.axis)
        elif joint.kind == "revolute":
            jm = pin.JointModelRevoluteUnaligned(joint.axis)
        else:
            raise AssertionError(f"no plain-angle Pinocchio joint for {joint.kind}")
        P = pin.SE3(joint.placement[:3, :3].copy(), joint.placement[:3, 3].copy())
        jid = model.addJoint(joint_id[joint.parent], jm, P, joint.name)
        body = robot.bodies[joint.child]
        model.appendBodyToJoint(
            jid, pin.Inertia(body.mass, body.com, body.inertia), pin.SE3.Identity()
        )
        joint_id[joint.child] = jid
    return model, joint_id
