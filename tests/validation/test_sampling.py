"""``mtr_dyn.validation.sampling``: per-robot seeds that do not depend on the other
robots, and sampled states inside the joint limits with unit quaternions."""

from __future__ import annotations

import math

import numpy as np
from helpers.ball_robots import ball_tree
from helpers.small_tree import tree

from mtr_dyn.validation.sampling import (
    ACCELERATION_RANGE,
    BASE_POSITION_RANGE,
    VELOCITY_RANGE,
    robot_seed,
    sample_states,
)


def test_a_robot_seed_depends_on_the_run_seed_and_the_name_only() -> None:
    assert robot_seed(0, "panda") == robot_seed(0, "panda")
    seeds = {robot_seed(s, n) for s in (0, 1, 2) for n in ("panda", "ur5", "talos")}
    assert len(seeds) == 9
    assert all(0 <= s < 2**32 for s in seeds)


def test_states_have_the_robots_shapes_and_repeat_with_the_seed() -> None:
    robot = tree(True)
    q, v, a = sample_states(robot, 5, 3)
    assert q.shape == (5, robot.nq) and v.shape == a.shape == (5, robot.nv)
    for x, y in zip((q, v, a), sample_states(robot, 5, 3), strict=True):
        np.testing.assert_array_equal(x, y)
    assert not np.array_equal(q, sample_states(robot, 5, 4)[0])


def test_states_are_within_the_limits_and_the_ranges() -> None:
    robot = tree(True)
    q, v, a = sample_states(robot, 200, 0)
    assert np.all(np.abs(q[:, 0:3]) <= BASE_POSITION_RANGE)
    np.testing.assert_allclose(np.linalg.norm(q[:, 3:7], axis=1), 1.0, rtol=0, atol=1e-15)
    assert np.all(np.abs(v) <= VELOCITY_RANGE) and np.all(np.abs(a) <= ACCELERATION_RANGE)
    for j, joint in enumerate(robot.joints):
        x = q[:, robot.q_index(j)]
        lo = joint.lower if math.isfinite(joint.lower) else -math.pi
        hi = joint.upper if math.isfinite(joint.upper) else math.pi
        assert np.all((lo <= x) & (x <= hi)), joint.name
        # uniform over the range: 200 draws cover most of it
        assert x.max() - x.min() > 0.8 * (hi - lo), joint.name


def test_ball_joints_get_unit_quaternions() -> None:
    robot = ball_tree(0, kinds=("ball", "revolute", "ball"), floating_base=False)
    q, _, _ = sample_states(robot, 50, 1)
    balls = [robot.q_index(j) for j, joint in enumerate(robot.joints) if joint.kind == "ball"]
    assert len(balls) == 2
    for i in balls:
        np.testing.assert_allclose(np.linalg.norm(q[:, i : i + 4], axis=1), 1.0, atol=1e-15)
    assert np.all(np.isfinite(q))
