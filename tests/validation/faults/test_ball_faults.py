"""The fault "ball-joint velocity taken in the parent frame" is caught against Pinocchio.

No robot of the standard (URDF) set has a ball joint, so the fault is checked here on
hand-built trees rebuilt in Pinocchio (tests/helpers/pinocchio_models.py), through the same
mistake the fault table uses (the ``evaluate_ours`` of the fault's Implementations).
"""

from __future__ import annotations

import numpy as np
import pytest
from helpers.ball_robots import ball_tree
from helpers.pinocchio_models import PIN_RTOL, pinocchio_model

from mtr_dyn.model.configuration import random_configuration
from mtr_dyn.validation.faults import injection as faults
from mtr_dyn.validation.implementations import DEFAULT

pin = pytest.importorskip("pinocchio")

# A caught mistake is at least 4 orders above the 1e-10 agreement (as in
# tests/validation/faults/test_injection.py's MIN_ORDERS).
MIN_CAUGHT = 1e-6


def _engine(model, data, q, v, a, joint_id, robot):  # noqa: ANN001, ANN202
    D = pin.crba(model, data, q)
    D = np.triu(D) + np.triu(D, 1).T
    g = pin.computeGeneralizedGravity(model, data, q)
    tau = pin.rnea(model, data, q, v, a)
    pin.computeJointJacobians(model, data, q)
    start = 0 if robot.floating_base else 1
    J = np.concatenate(
        [
            pin.getJointJacobian(model, data, joint_id[b], pin.LOCAL_WORLD_ALIGNED)
            for b in range(start, len(robot.bodies))
        ]
    )
    return {"mass_matrix": D, "gravity": g, "inverse_dynamics": tau, "jacobian": J}


def _worst(robot, model, joint_id, seed: int, impl=DEFAULT) -> dict[str, float]:  # noqa: ANN001
    data = model.createData()
    rng = np.random.default_rng(seed)
    q = random_configuration(robot, rng, 3)
    v, a = rng.normal(size=(3, robot.nv)), rng.normal(size=(3, robot.nv))
    ours = impl.evaluate_ours(robot, q, v, a, np.zeros_like(v))
    worst: dict[str, float] = {}
    for i in range(3):
        ref = _engine(model, data, q[i], v[i], a[i], joint_id, robot)
        for name, value in ref.items():
            err = np.linalg.norm(ours[name][i] - value) / np.linalg.norm(value)
            worst[name] = max(worst.get(name, 0.0), float(err))
    return worst


@pytest.mark.parametrize("floating", [False, True])
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_ball_velocity_in_parent_frame_is_caught(seed: int, floating: bool) -> None:
    (fault,) = faults.BALL_FAULTS
    assert fault.name == "ball_velocity_parent_frame"
    robot = ball_tree(seed, kinds=("revolute", "ball", "prismatic", "ball"), floating_base=floating)
    model, joint_id = pinocchio_model(robot)
    clean = _worst(robot, model, joint_id, seed)
    assert max(clean.values()) < PIN_RTOL, clean
    faulty = _worst(robot, model, joint_id, seed, fault.implementations())
    caught = {k for k, e in faulty.items() if e > MIN_CAUGHT}
    assert caught & set(fault.quantities) >= {"jacobian", "mass_matrix", "gravity"}, faulty
    # Nothing leaks into the default implementations.
    assert max(_worst(robot, model, joint_id, seed).values()) < PIN_RTOL


def test_fault_is_invisible_at_the_identity_quaternion() -> None:
    """The two frames coincide while the ball has not turned: the fault needs a turned
    ball to show, which random_configuration always gives (and neutral never)."""
    robot = ball_tree(0, kinds=("ball", "revolute"))
    q = np.array([0.0, 0.0, 0.0, 1.0, 0.3])
    from mtr_dyn.kinematics.forward import forward_kinematics_batch

    kin = forward_kinematics_batch(robot, q[None])
    bad = faults.ball_axes_in_parent_frame(robot, q[None])
    assert np.allclose(kin.z, bad.z, atol=1e-15)
