"""Ball joints against Pinocchio: the same random trees built in Pinocchio directly
(``JointModelSpherical``, ``addJoint``, ``appendBodyToJoint``), compared at 1e-10.

Pinocchio's spherical joint has our layout: q the quaternion (x, y, z, w) of the
child in the joint frame, v the angular velocity in the child frame (local).
"""

from __future__ import annotations

import numpy as np
import pytest
from helpers.ball_robots import ball_tree

from mtr_dyn.dynamics import euler_lagrange as dyn
from mtr_dyn.kinematics.jacobian import link_jacobians
from mtr_dyn.model.configuration import random_configuration
from mtr_dyn.model.robot import Robot

pin = pytest.importorskip("pinocchio")

# Two independent float64 implementations of the same sums on O(1) numbers (masses
# 0.5-3 kg, lengths ≤ 1 m, ≤ 8 bodies): round-off ~1e-14; the issue asks for 1e-10.
PIN_RTOL = 1e-10


def pinocchio_model(robot: Robot) -> pin.Model:
    """Our tree rebuilt in Pinocchio, body by body, with the same numbers."""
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


def _rel(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.linalg.norm(a - b) / max(np.linalg.norm(b), 1e-300))


CASES = [
    (seed, fb, kinds)
    for seed in range(4)
    for fb in (False, True)
    for kinds in (
        ("ball",),
        ("ball", "revolute", "ball", "prismatic"),
        ("revolute", "ball", "ball", "ball", "revolute"),
    )
]


@pytest.mark.parametrize(("seed", "floating", "kinds"), CASES)
def test_ball_trees_agree_with_pinocchio(seed: int, floating: bool, kinds: tuple) -> None:
    robot = ball_tree(seed, kinds=kinds, floating_base=floating)
    model, joint_id = pinocchio_model(robot)
    data = model.createData()
    assert (model.nq, model.nv) == (robot.nq, robot.nv)
    rng = np.random.default_rng(seed)
    for _ in range(3):
        q = random_configuration(robot, rng)
        v, a = rng.normal(size=robot.nv), rng.normal(size=robot.nv)
        D_pin = pin.crba(model, data, q)
        D_pin = np.triu(D_pin) + np.triu(D_pin, 1).T
        assert _rel(dyn.mass_matrix(robot, q), D_pin) < PIN_RTOL
        nle = pin.nonLinearEffects(model, data, q, v)
        assert _rel(dyn.bias_forces(robot, q, v), nle) < PIN_RTOL
        C = dyn.coriolis_matrix(robot, q, v)
        assert _rel(C @ v + dyn.gravity_vector(robot, q), nle) < PIN_RTOL
        tau = pin.rnea(model, data, q, v, a)
        assert _rel(dyn.inverse_dynamics(robot, q, v, a), tau) < PIN_RTOL
        assert _rel(dyn.forward_dynamics(robot, q, v, tau), pin.aba(model, data, q, v, tau)) < 1e-8
        pin.computeJointJacobians(model, data, q)
        J = link_jacobians(robot, q)
        for b in range(0 if floating else 1, len(robot.bodies)):
            Jp = pin.getJointJacobian(model, data, joint_id[b], pin.LOCAL_WORLD_ALIGNED)
            assert _rel(J[b], Jp) < PIN_RTOL, b
        pin.computeAllTerms(model, data, q, v)
        assert (
            _rel(dyn.kinetic_energy(robot, q, v), pin.computeKineticEnergy(model, data, q, v))
            < PIN_RTOL
        )
