"""Model against model: each edit is named as the element it changed, by the amount it
changed, and nothing else is."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from helpers.kernel_cases import random_tree
from hypothesis import given
from hypothesis import strategies as st

from mtr_dyn.dynamics.euler_lagrange import gravity_vector, mass_matrix
from mtr_dyn.errors import ModelError
from mtr_dyn.model.configuration import random_configuration
from mtr_dyn.model.diff import (
    Difference,
    match_joints,
    model_differences,
    model_scale,
    significant,
    state_maps,
)
from mtr_dyn.model.robot import Body, Joint, Robot
from mtr_dyn.model.rotations import matrix_from_axis_angle

#: An amount recomputed from the edit agrees with the diff's to float round-off of a
#: few operations on numbers of order 1.
AMOUNT_RTOL = 1e-9

seeds = st.integers(0, 2**32 - 1)


def _with_joint(robot: Robot, j: int, **changes: object) -> Robot:
    joints = list(robot.joints)
    old = joints[j]
    fields = {f: getattr(old, f) for f in ("name", "kind", "parent", "child", "placement",
                                            "axis", "lower", "upper", "velocity", "effort",
                                            "damping", "friction", "mimic")}
    joints[j] = Joint(**{**fields, **changes})
    return robot.replace(joints=tuple(joints))


def _with_body(robot: Robot, k: int, **changes: object) -> Robot:
    bodies = list(robot.bodies)
    old = bodies[k]
    fields = {"name": old.name, "mass": old.mass, "com": old.com, "inertia": old.inertia,
              "links": old.links}
    bodies[k] = Body(**{**fields, **changes})
    return robot.replace(bodies=tuple(bodies))


def _only(diffs: list[Difference]) -> Difference:
    assert len(diffs) == 1, [d.text() for d in diffs]
    return diffs[0]


@given(seeds, st.booleans())
def test_a_model_against_itself_has_no_difference(seed: int, floating: bool) -> None:
    robot = random_tree(seed, floating=floating)
    assert model_differences(robot, robot) == []


@given(seeds, st.integers(0, 6), st.floats(1e-6, 0.1))
def test_a_moved_origin_is_that_joint_translation(seed: int, j: int, delta: float) -> None:
    robot = random_tree(seed)
    direction = np.random.default_rng(seed).normal(size=3)
    P = robot.joints[j].placement.copy()
    P[:3, 3] += delta * direction / np.linalg.norm(direction)
    d = _only(model_differences(robot, _with_joint(robot, j, placement=P)))
    assert (d.element, d.name, d.field, d.unit) == ("joint", f"j{j + 1}", "origin_translation", "m")
    assert d.amount == pytest.approx(delta, rel=AMOUNT_RTOL)


@given(seeds, st.integers(0, 6), st.floats(1e-6, 3.0))
def test_a_tilted_axis_is_that_joint_axis(seed: int, j: int, angle: float) -> None:
    robot = random_tree(seed)
    axis = robot.joints[j].axis
    perpendicular = np.cross(axis, [1.0, 0.0, 0.0] if abs(axis[0]) < 0.9 else [0.0, 1.0, 0.0])
    R = matrix_from_axis_angle(perpendicular / np.linalg.norm(perpendicular), angle)
    d = _only(model_differences(robot, _with_joint(robot, j, axis=R @ axis)))
    assert (d.name, d.field, d.unit) == (f"j{j + 1}", "axis", "rad")
    assert d.amount == pytest.approx(angle, rel=AMOUNT_RTOL)


@given(seeds, st.integers(1, 7), st.floats(0.1, 10.0).filter(lambda k: abs(k - 1) > 1e-6))
def test_a_scaled_mass_is_that_body_mass(seed: int, k: int, factor: float) -> None:
    robot = random_tree(seed)
    m = robot.bodies[k].mass
    d = _only(model_differences(robot, _with_body(robot, k, mass=m * factor)))
    assert (d.element, d.name, d.field, d.unit) == ("body", f"b{k}", "mass", "kg")
    assert d.amount == pytest.approx(abs(m * factor - m), rel=AMOUNT_RTOL)


@given(seeds, st.integers(1, 7), st.floats(1e-3, 10.0))
def test_a_scaled_inertia_is_relative(seed: int, k: int, extra: float) -> None:
    robot = random_tree(seed)
    inertia = robot.bodies[k].inertia
    d = _only(model_differences(robot, _with_body(robot, k, inertia=inertia * (1 + extra))))
    assert (d.field, d.unit) == ("inertia", "relative")
    assert d.amount == pytest.approx(extra, rel=AMOUNT_RTOL)


def test_a_fixed_base_mass_is_no_difference_a_floating_one_is() -> None:
    robot = random_tree(6)
    assert model_differences(robot, _with_body(robot, 0, mass=50.0)) == []
    floating = random_tree(6, floating=True)
    d = _only(model_differences(floating, _with_body(floating, 0, mass=50.0)))
    assert (d.name, d.field) == ("b0", "mass")


def test_limits_damping_armature_and_turned_origin_each_named() -> None:
    robot = random_tree(3)
    turned = robot.joints[1].placement.copy()
    turned[:3, :3] = turned[:3, :3] @ matrix_from_axis_angle(np.array([0.0, 0.0, 1.0]), 0.25)
    edited = _with_joint(robot, 0, lower=-1.0, upper=2.0, damping=0.5)
    edited = _with_joint(edited, 1, placement=turned)
    arm = np.zeros(robot.nv)
    arm[robot.v_index(4)] = 0.1
    edited = edited.replace(armature=arm)
    got = {(d.name, d.field): d.amount for d in model_differences(robot, edited)}
    assert got.pop(("j1", "lower")) == math.inf  # -inf before: an unbounded joint bounded
    lower = next(d for d in model_differences(robot, edited) if d.field == "lower")
    assert json.loads(json.dumps(lower.to_json(), allow_nan=False))["amount"] == "inf"
    assert got.pop(("j1", "upper")) == math.inf
    assert got.pop(("j1", "damping")) == pytest.approx(0.5)
    assert got.pop(("j2", "origin_rotation")) == pytest.approx(0.25, rel=AMOUNT_RTOL)
    # a turned joint frame turns its axis too, unless the axis is the turning axis
    got.pop(("j2", "axis"), None)
    assert got.pop(("j5", "armature")) == pytest.approx(0.1)
    assert got == {}


def test_renamed_joint_needs_a_map() -> None:
    robot = random_tree(4)
    renamed = _with_joint(robot, 2, name="elbow")
    diffs = model_differences(robot, renamed)
    assert {(d.name, d.field, d.a, d.b) for d in diffs} == {
        ("j3", "present", True, False), ("elbow", "present", False, True)}
    assert model_differences(robot, renamed, joint_map={"j3": "elbow"}) == []
    with pytest.raises(ModelError, match="B has no joint 'wrist'"):
        match_joints(robot, renamed, {"j3": "wrist"})
    with pytest.raises(ModelError, match="only in A: 'j3'.*only in B: 'elbow'"):
        state_maps(robot, renamed, match_joints(robot, renamed))


def _reordered(robot: Robot, order: list[int]) -> Robot:
    """The same tree with its bodies numbered in another topological order (``order``:
    old body indices, the root first)."""
    new = {old: i for i, old in enumerate(order)}
    by_child = {j.child: j for j in robot.joints}
    joints = []
    for old in order[1:]:
        j = by_child[old]
        joints.append(Joint(j.name, j.kind, new[j.parent], new[old], j.placement, j.axis))
    return robot.replace(bodies=tuple(robot.bodies[o] for o in order), joints=tuple(joints))


@given(seeds)
def test_state_maps_carry_a_state_and_the_results_between_dof_orders(seed: int) -> None:
    """The same tree numbered in another order: B's D and g in A's order are A's."""
    a = random_tree(seed)
    b = _reordered(a, [0, 6, 7, 1, 4, 5, 2, 3])  # TREE_PARENTS' branches swapped
    assert model_differences(a, b) == []
    q_index, v_index = state_maps(a, b, match_joints(a, b))
    assert sorted(v_index) == list(range(a.nv)) and list(v_index) != list(range(a.nv))
    q_a = random_configuration(a, np.random.default_rng(seed))
    q_b = np.empty(b.nq)
    q_b[q_index] = q_a
    D_a, D_b = mass_matrix(a, q_a), mass_matrix(b, q_b)
    np.testing.assert_allclose(D_b[np.ix_(v_index, v_index)], D_a, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(gravity_vector(b, q_b)[v_index], gravity_vector(a, q_a),
                               rtol=1e-12, atol=1e-12)


def test_significance_is_judged_at_the_robot_scale() -> None:
    robot = random_tree(5)
    L, M = model_scale(robot)
    assert L > 0.1 and M == pytest.approx(sum(b.mass for b in robot.bodies))
    small = Difference("joint", "j1", "origin_translation", [0, 0, 0], [0, 0, 1e-9], 1e-9, "m")
    assert not significant(small, 1e-6, L, M) and significant(small, 1e-12, L, M)
    kind = Difference("joint", "j1", "kind", "revolute", "prismatic", None, "")
    assert significant(kind, 0.5, L, M)
    text = Difference("body", "b\x1b[31m", "mass", 1.0, 1.5, 0.5, "kg").text()
    assert "\x1b" not in text and "differs by 5.000e-01 kg" in text
