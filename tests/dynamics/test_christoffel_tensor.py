"""``mtr_dyn.dynamics.christoffel_tensor.body_columns``: each body's centre-of-mass
Jacobian columns on its support, against central differences of the com position and
of the body rotation along each velocity direction (``configuration.integrate``), and
its world inertia ``R I Rᵀ`` against the body's own tensor. (C, Ḋ and the Christoffel
symbols that are built from these columns: tests/dynamics/test_euler_lagrange.py and
test_coriolis_matrix.py.)
"""

from __future__ import annotations

import numpy as np
import pytest
from helpers.ball_robots import ball_tree
from helpers.small_tree import tree

from mtr_dyn.dynamics.christoffel_tensor import body_columns
from mtr_dyn.kinematics.forward import forward_kinematics_batch
from mtr_dyn.model.configuration import integrate, random_configuration
from mtr_dyn.model.robot import Robot
from mtr_dyn.model.rotations import log_map

# Central differences of step H on metre-scale trees: truncation ~H², round-off
# ~eps/H, both ~1e-10; a wrong column (axis, lever arm, support) is O(1).
H = 1e-5
FD_ATOL = 1e-8

ROBOTS = {
    "tree fixed": lambda: tree(False),
    "tree floating": lambda: tree(True),
    "ball tree": lambda: ball_tree(2, kinds=("revolute", "ball", "prismatic"), floating_base=True),
}


def _com_and_rotation(robot: Robot, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    kin = forward_kinematics_batch(robot, q[None])
    return kin.com[0], kin.R[0]


@pytest.mark.parametrize("name", sorted(ROBOTS))
def test_columns_are_the_com_and_angular_velocities(name: str) -> None:
    robot = ROBOTS[name]()
    q = random_configuration(robot, np.random.default_rng(8))
    kin = forward_kinematics_batch(robot, q[None])
    columns = body_columns(robot, kin)
    assert len(columns) == len(robot.bodies)
    Jv_fd = np.zeros((len(robot.bodies), 3, robot.nv))
    Jw_fd = np.zeros_like(Jv_fd)
    for k in range(robot.nv):
        dv = np.zeros(robot.nv)
        dv[k] = H
        cp, Rp = _com_and_rotation(robot, integrate(robot, q, dv))
        cm, Rm = _com_and_rotation(robot, integrate(robot, q, -dv))
        Jv_fd[:, :, k] = (cp - cm) / (2 * H)
        for b in range(len(robot.bodies)):
            Jw_fd[b, :, k] = log_map(Rp[b] @ Rm[b].T) / (2 * H)
    for b, col in enumerate(columns):
        Jv = np.zeros((3, robot.nv))
        Jw = np.zeros((3, robot.nv))
        Jv[:, col.cols] = col.Jv[0].T
        Jw[:, col.cols] = col.Jw[0].T
        np.testing.assert_allclose(Jv, Jv_fd[b], rtol=0, atol=FD_ATOL, err_msg=f"body {b}")
        np.testing.assert_allclose(Jw, Jw_fd[b], rtol=0, atol=FD_ATOL, err_msg=f"body {b}")
        # Outside its columns the body does not move: the support is complete.
        rest = np.setdiff1d(np.arange(robot.nv), col.cols)
        assert np.max(np.abs(Jv_fd[b][:, rest]), initial=0.0) < FD_ATOL
        assert col.mass == robot.bodies[b].mass
        R = kin.R[0, b]
        np.testing.assert_allclose(col.inertia_world[0], R @ robot.bodies[b].inertia @ R.T,
                                   rtol=0, atol=1e-14)


def test_column_kinds_follow_the_joints() -> None:
    robot = ROBOTS["ball tree"]()
    q = random_configuration(robot, np.random.default_rng(0))
    kin = forward_kinematics_batch(robot, q[None])
    last = body_columns(robot, kin)[-1]
    n_base = int(np.sum(~last.is_joint))
    assert n_base == 6 and np.all(last.joint[:6] == -1)
    assert list(last.revolute[:6]) == [False] * 3 + [True] * 3  # base v_lin, then ω
    assert np.all(last.ball == np.array([j >= 0 and robot.joints[j].is_ball for j in last.joint]))
    slides = [j >= 0 and robot.joints[j].kind == "prismatic" for j in last.joint]
    assert np.all(last.revolute[6:] == ~np.array(slides[6:]))
