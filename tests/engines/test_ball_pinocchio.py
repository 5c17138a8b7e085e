"""Ball joints against Pinocchio: the same random trees built in Pinocchio directly
(tests/helpers/pinocchio_models.py), compared at 1e-10.
"""

from __future__ import annotations

import numpy as np
import pytest
from helpers.ball_robots import ball_tree
from helpers.pinocchio_models import PIN_RTOL, pinocchio_model

from mtr_dyn.dynamics import euler_lagrange as dyn
from mtr_dyn.kinematics.jacobian import link_jacobians
from mtr_dyn.model.configuration import random_configuration

pin = pytest.importorskip("pinocchio")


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
