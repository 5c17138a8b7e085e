"""``neutral`` and ``random_configuration`` (issue 10, item 4): Pinocchio's
``neutral`` and ``randomConfiguration`` in this package's layout of q.
"""

from __future__ import annotations

import dataclasses
import inspect
import math

import numpy as np
import pytest
from helpers.small_tree import tree

import mtr_dyn
from mtr_dyn.model.rotations import matrix_from_quaternion
from mtr_dyn.model.state import QUATERNION_NORM_TOL


# ------------------------------------------------- neutral and random q ------
def _limited_robot() -> mtr_dyn.Robot:
    """The tree with a half-bounded revolute joint (ja: lower only) and its other
    joints as parsed (jb prismatic [-2, 2], jc continuous)."""
    robot = tree(True)
    joints = list(robot.joints)
    joints[0] = dataclasses.replace(joints[0], lower=0.5, upper=math.inf)
    return robot.replace(joints=tuple(joints))


def test_neutral_is_zero_with_the_identity_quaternion() -> None:
    expected = np.zeros(10)
    expected[6] = 1.0
    np.testing.assert_array_equal(mtr_dyn.neutral(tree(True)), expected)
    np.testing.assert_array_equal(mtr_dyn.neutral(tree(False)), np.zeros(3))
    np.testing.assert_array_equal(mtr_dyn.neutral(tree(True), 2), np.stack([expected] * 2))
    mtr_dyn.mass_matrix(tree(True), mtr_dyn.neutral(tree(True)))  # accepted


N_RANDOM = 4000


@pytest.fixture(scope="module")
def random_q() -> np.ndarray:
    return mtr_dyn.random_configuration(_limited_robot(), np.random.default_rng(2026), N_RANDOM)


def test_random_configurations_are_accepted_by_every_formula(random_q) -> None:
    robot = _limited_robot()
    D = mtr_dyn.mass_matrix(robot, random_q)
    assert D.shape == (N_RANDOM, robot.nv, robot.nv)
    assert np.all(np.linalg.eigvalsh(D)[:, 0] > 0)


# Shoemake's quaternion has norm sqrt((1 − u) + u) = 1 up to a few roundings.
UNIT_NORM_ATOL = 8 * np.finfo(float).eps


def test_random_quaternions_are_unit(random_q) -> None:
    norm = np.linalg.norm(random_q[:, 3:7], axis=1)
    assert np.max(np.abs(norm - 1.0)) <= UNIT_NORM_ATOL < QUATERNION_NORM_TOL


def test_random_joints_are_within_their_limits_or_the_documented_ranges(random_q) -> None:
    from mtr_dyn.model.configuration import UNBOUNDED_ANGLE_RANGE, UNBOUNDED_LENGTH_RANGE

    robot = _limited_robot()
    qj = random_q[:, robot.base_nq :]
    ranges = {
        "ja": (0.5, 0.5 + 2 * UNBOUNDED_ANGLE_RANGE),  # half-bounded: one turn from lower
        "jb": (-2.0, 2.0),  # the URDF limits
        "jc": (-UNBOUNDED_ANGLE_RANGE, UNBOUNDED_ANGLE_RANGE),  # continuous
    }
    for j, name in enumerate(robot.joint_names):
        lo, hi = ranges[name]
        assert np.all((lo <= qj[:, j]) & (qj[:, j] <= hi)), name
        # Uniform: the draws fill the range (4000 draws leave no gap of 1 % of it).
        assert np.min(qj[:, j]) - lo < 0.01 * (hi - lo) and hi - np.max(qj[:, j]) < 0.01 * (hi - lo)
    base = random_q[:, 0:3]
    assert np.all(np.abs(base) <= UNBOUNDED_LENGTH_RANGE)


def test_random_rotations_are_uniform_on_so3(random_q) -> None:
    # Haar measure on SO(3): the rotation angle θ has CDF F(θ) = (θ − sin θ)/π,
    # and E[R] = 0. Kolmogorov-Smirnov bound 1.95/√N is the 0.1 % level; the
    # seed is fixed, so the test is deterministic.
    R = matrix_from_quaternion(random_q[:, 3:7])
    theta = np.sort(np.arccos(np.clip((np.trace(R, axis1=1, axis2=2) - 1) / 2, -1, 1)))
    F = (theta - np.sin(theta)) / np.pi
    ecdf = np.arange(1, N_RANDOM + 1) / N_RANDOM
    ks = max(np.max(ecdf - F), np.max(F - (ecdf - 1 / N_RANDOM)))
    assert ks < 1.95 / math.sqrt(N_RANDOM)
    # Each entry of R has variance 1/3: 5 standard deviations of the mean.
    assert np.max(np.abs(R.mean(axis=0))) < 5 * math.sqrt(1 / 3 / N_RANDOM)


def test_random_configuration_is_deterministic_for_a_seed() -> None:
    robot = _limited_robot()
    a = mtr_dyn.random_configuration(robot, np.random.default_rng(7), 5)
    b = mtr_dyn.random_configuration(robot, np.random.default_rng(7), 5)
    c = mtr_dyn.random_configuration(robot, np.random.default_rng(8), 5)
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, c)
    assert mtr_dyn.random_configuration(robot, np.random.default_rng(7)).shape == (robot.nq,)


@pytest.mark.parametrize("rng", [0, None, np.random.RandomState(0)])
def test_random_configuration_needs_a_generator(rng) -> None:
    with pytest.raises(mtr_dyn.StateError, match="numpy.random.Generator"):
        mtr_dyn.random_configuration(tree(False), rng)


@pytest.mark.parametrize("size", [-1, 2.5, "3", True])
def test_a_bad_size_is_a_state_error(size) -> None:
    with pytest.raises(mtr_dyn.StateError, match="size"):
        mtr_dyn.neutral(tree(False), size)


def test_limits_that_exclude_every_q_are_a_model_error() -> None:
    robot = tree(False)
    joints = list(robot.joints)
    joints[1] = dataclasses.replace(joints[1], lower=1.0, upper=-1.0)
    with pytest.raises(mtr_dyn.ModelError, match="jb.*lower limit 1.0 > upper limit -1.0"):
        mtr_dyn.random_configuration(robot.replace(joints=tuple(joints)), np.random.default_rng(0))


def test_signatures_are_typed() -> None:
    for fn in (mtr_dyn.neutral, mtr_dyn.random_configuration):
        sig = inspect.signature(fn)
        assert sig.return_annotation != inspect.Signature.empty
        assert all(p.annotation != inspect.Parameter.empty for p in sig.parameters.values())


# ------------------------------------------- against Pinocchio's own helpers --
ENGINE_ROBOTS = ["panda", "solo12", "talos"]  # fixed base; floating; 32 joints, other order


def _pin_q(robot: mtr_dyn.Robot, model, q: np.ndarray) -> np.ndarray:
    """Our q in Pinocchio's layout, joints matched by name (continuous: cos, sin)."""
    q_pin = np.zeros(model.nq)
    if robot.floating_base:
        q_pin[:7] = q[:7]
    for j, name in enumerate(robot.joint_names):
        jid = model.getJointId(name)
        iq, x = model.idx_qs[jid], q[robot.base_nq + j]
        q_pin[iq : iq + model.nqs[jid]] = [math.cos(x), math.sin(x)] if model.nqs[jid] == 2 else x
    return q_pin


@pytest.mark.engines
@pytest.mark.parametrize("name", ENGINE_ROBOTS)
def test_neutral_and_random_agree_with_pinocchio(name: str) -> None:
    import pinocchio as pin

    from mtr_dyn.io.registry import robot_record

    rec = robot_record(name)
    robot = mtr_dyn.load_urdf(rec.urdf_path, rec.free_flyer)
    model = (pin.buildModelFromUrdf(rec.urdf_path, pin.JointModelFreeFlyer())
             if rec.free_flyer else pin.buildModelFromUrdf(rec.urdf_path))  # fmt: skip
    np.testing.assert_array_equal(_pin_q(robot, model, mtr_dyn.neutral(robot)), pin.neutral(model))
    lo, hi = model.lowerPositionLimit, model.upperPositionLimit
    one_dof = [model.idx_qs[model.getJointId(n)] for n in robot.joint_names
               if model.nqs[model.getJointId(n)] == 1]  # fmt: skip
    for q in mtr_dyn.random_configuration(robot, np.random.default_rng(4), 50):
        q_pin = _pin_q(robot, model, q)
        assert np.all((lo[one_dof] <= q_pin[one_dof]) & (q_pin[one_dof] <= hi[one_dof]))
        if robot.floating_base:
            assert abs(np.linalg.norm(q_pin[3:7]) - 1.0) <= UNIT_NORM_ATOL
