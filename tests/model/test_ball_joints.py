"""Ball (spherical) joints: the model API, the quaternion rule, reference configurations."""

from __future__ import annotations

import numpy as np
import pytest
from helpers.ball_robots import ball_tree

from mtr_dyn.errors import ModelError, StateError
from mtr_dyn.model.configuration import neutral, random_configuration
from mtr_dyn.model.robot import Joint
from mtr_dyn.model.state import configuration


def test_sizes_and_indices_fixed_base() -> None:
    robot = ball_tree(kinds=("ball", "revolute", "ball", "prismatic"), parents=(0, 1, 1, 3))
    assert (robot.nq, robot.nv) == (4 + 1 + 4 + 1, 3 + 1 + 3 + 1)
    assert [robot.q_index(j) for j in range(4)] == [0, 4, 5, 9]
    assert [robot.v_index(j) for j in range(4)] == [0, 3, 4, 7]
    assert [(j.nq, j.nv) for j in robot.joints] == [(4, 3), (1, 1), (4, 3), (1, 1)]
    assert robot.dof_names == ("j0_wx", "j0_wy", "j0_wz", "j1", "j2_wx", "j2_wy", "j2_wz", "j3")
    assert robot.has_ball
    assert robot.armature.shape == (8,)


def test_sizes_and_indices_floating_base() -> None:
    robot = ball_tree(kinds=("revolute", "ball"), parents=(0, 1), floating_base=True)
    assert (robot.nq, robot.nv) == (7 + 1 + 4, 6 + 1 + 3)
    assert [robot.q_index(j) for j in range(2)] == [7, 8]
    assert [robot.v_index(j) for j in range(2)] == [6, 7]
    assert robot.dof_names[6:] == ("j0", "j1_wx", "j1_wy", "j1_wz")


def test_one_dof_robots_unchanged() -> None:
    robot = ball_tree(kinds=("revolute", "prismatic", "continuous"), parents=(0, 1, 1))
    assert not robot.has_ball
    assert [robot.q_index(j) for j in range(3)] == [0, 1, 2] == [robot.v_index(j) for j in range(3)]
    assert robot.dof_names == robot.joint_names


@pytest.mark.parametrize("j", [-1, 4, 1.0, True, "j0"])
def test_index_of_a_missing_joint_is_an_index_error(j: object) -> None:
    robot = ball_tree()
    with pytest.raises(IndexError, match="has no joint"):
        robot.q_index(j)  # type: ignore[arg-type]
    with pytest.raises(IndexError, match="has no joint"):
        robot.v_index(j)  # type: ignore[arg-type]


def test_ball_axis_is_zero_and_limits_must_be_infinite() -> None:
    P = np.eye(4)
    joint = Joint("b", "ball", 0, 1, P, (0.0, 0.0, 1.0))
    assert np.array_equal(joint.axis, np.zeros(3))
    with pytest.raises(ModelError, match="ball joints take no limits"):
        Joint("b", "ball", 0, 1, P, (0.0, 0.0, 1.0), -1.0, 1.0)
    with pytest.raises(ModelError, match="kind 'spherical'"):
        Joint("b", "spherical", 0, 1, P, (0.0, 0.0, 1.0))  # type: ignore[arg-type]


def test_neutral_is_identity_quaternion() -> None:
    robot = ball_tree(kinds=("ball", "revolute", "ball"), parents=(0, 1, 0), floating_base=True)
    q = neutral(robot)
    expected = np.zeros(robot.nq)
    expected[6] = expected[7 + 3] = expected[7 + 4 + 1 + 3] = 1.0
    assert np.array_equal(q, expected)
    assert neutral(robot, 3).shape == (3, robot.nq)
    assert np.array_equal(neutral(robot, 3)[2], expected)


def test_random_configuration_has_unit_ball_quaternions() -> None:
    robot = ball_tree(kinds=("ball", "revolute", "ball"), parents=(0, 1, 0))
    q = random_configuration(robot, np.random.default_rng(1), 1000)
    for s in (0, 5):
        np.testing.assert_allclose(np.linalg.norm(q[:, s : s + 4], axis=1), 1.0, atol=1e-15)
        # Uniform on SO(3): the mean of the quaternion's components is 0 (|mean| < 5 σ).
        assert np.all(np.abs(q[:, s : s + 4].mean(axis=0)) < 5 * 0.5 / np.sqrt(1000))
    assert np.all(np.abs(q[:, 4]) <= 1.0)  # the revolute joint within its limits ±1
    again = random_configuration(robot, np.random.default_rng(1), 1000)
    assert np.array_equal(q, again)
    assert random_configuration(robot, np.random.default_rng(1)).shape == (robot.nq,)


def test_ball_quaternion_rule() -> None:
    robot = ball_tree(kinds=("revolute", "ball"), parents=(0, 1))
    q = neutral(robot)
    q[1:5] = [0.0, 0.0, 0.0, 1.0 + 5e-7]  # within the tolerance: renormalised exactly
    qb, single = configuration(robot, q)
    assert single and qb[0, 4] == 1.0
    q[1:5] = [0.1, 0.0, 0.0, 1.0]
    with pytest.raises(StateError, match=r"quaternion of ball joint 'j1'.*q\[1:5\].*norm"):
        configuration(robot, q)
    batch = neutral(robot, 3)
    batch[2, 1:5] = 0.0
    with pytest.raises(StateError, match=r"row 2"):
        configuration(robot, batch)


# ------------------------------------------------------ statics and rmrc --
# Duality against the recursion: two routes summing ≤ 5 bodies' moments of O(1)
# numbers, a few dozen flops each: 1e-12 relative leaves a wide margin over round-off.
STATICS_RTOL = 1e-12


@pytest.mark.parametrize("floating", [False, True])
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_static_recursion_equals_duality_with_ball_joints(seed: int, floating: bool) -> None:
    from mtr_dyn.kinematics.statics import joint_torques_from_wrench, static_recursion

    robot = ball_tree(seed, kinds=("ball", "revolute", "ball", "prismatic"), floating_base=floating)
    rng = np.random.default_rng(seed)
    q = random_configuration(robot, rng, 3)
    W = rng.normal(size=(3, 6))
    for link in ("body2", "body4"):
        tau_rec = static_recursion(robot, q, link, W, point=(0.1, -0.2, 0.05))
        tau_dual = joint_torques_from_wrench(robot, q, link, W, point=(0.1, -0.2, 0.05))
        err = np.linalg.norm(tau_rec - tau_dual) / np.linalg.norm(tau_dual)
        assert err < STATICS_RTOL


def test_inverse_kinematics_turns_ball_joints() -> None:
    """solve_ik reaches a pose of a chain of two ball joints (steps by quaternion
    products: q stays a unit quaternion per ball)."""
    from mtr_dyn.kinematics.forward import link_pose
    from mtr_dyn.kinematics.rmrc import solve_ik

    robot = ball_tree(3, kinds=("ball", "ball"), parents=(0, 1))
    rng = np.random.default_rng(3)
    target = link_pose(robot, random_configuration(robot, rng), "body2")
    res = solve_ik(robot, neutral(robot), "body2", target, max_steps=500)
    assert res.converged, res
    for s in (0, 4):
        assert abs(np.linalg.norm(res.q[s : s + 4]) - 1.0) < 1e-12
    assert np.abs(link_pose(robot, res.q, "body2") - target).max() < 1e-8
