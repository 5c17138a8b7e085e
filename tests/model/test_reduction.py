"""lock_joints: a reduced model with joints fixed at a reference configuration.

Laws (random trees of tests/helpers/strategies.py, fixed and floating bases):

* D of the reduced model at the kept coordinates equals the principal sub-matrix
  of D of the full model at q_ref (the locked rates are zero, so the kinetic energy
  is the same quadratic form of the kept rates);
* g of the reduced model equals the sub-vector of g of the full model at q_ref;
* frames keep their world poses; the total mass is unchanged;
* locking nothing returns an equal model.

And one real robot against Pinocchio's buildReducedModel.
"""

from __future__ import annotations

import numpy as np
import pytest
from helpers.record import record
from helpers.strategies import configurations, robots
from helpers.tolerances import rel_err, sum_rtol
from hypothesis import given, settings
from hypothesis import strategies as st

from mtr_dyn import (
    StateError,
    UnknownNameError,
    gravity_vector,
    link_pose,
    lock_joints,
    mass_matrix,
)
from mtr_dyn.model.robot import Robot

MIN_MASS, MAX_MASS = 1e-3, 1e3

# The reduced D and g sum the same per-body terms as the full ones, only grouped
# differently (a merged body's parallel-axis term replaces its own): the round-off
# of a sum of per-body terms, sum_rtol(n_bodies) (64 eps per body, ~1e-13 at 8 bodies).
# Poses of moved frames: a product of up to depth 4x4 transforms of O(1) numbers,
# the same bound per body.


@st.composite
def reductions(draw: st.DrawFn) -> tuple[Robot, np.ndarray, list[str]]:
    robot, _ = draw(robots(8, None, MIN_MASS, MAX_MASS))
    q_ref = draw(configurations(robot))
    flags = [draw(st.booleans()) for _ in robot.joints]
    locked = [j.name for j, f in zip(robot.joints, flags, strict=True) if f]
    if not robot.floating_base and len(locked) == robot.n_joints:
        locked = locked[:-1]  # locking every joint of a fixed base is refused (tested below)
    return robot, q_ref, locked


def _kept(robot: Robot, locked: list[str]) -> tuple[list[int], list[int]]:
    """(kept q indices, kept v indices) of the full model."""
    keep = [j for j, joint in enumerate(robot.joints) if joint.name not in locked]
    q_idx = list(range(robot.base_nq)) + [robot.base_nq + j for j in keep]
    v_idx = list(range(robot.base_nv)) + [robot.base_nv + j for j in keep]
    return q_idx, v_idx


def _force_scale(robot: Robot, q: np.ndarray) -> float:
    """m |g| L: the size of the terms g is summed from (L: farthest com or origin)."""
    from mtr_dyn.kinematics.forward import forward_kinematics

    kin = forward_kinematics(robot, q)
    reach = float(np.max(np.linalg.norm(kin.com[0] - kin.p[0, 0], axis=1), initial=0.0))
    return robot.mass * float(np.linalg.norm(robot.gravity)) * max(reach, 1e-3)


@settings(max_examples=150, deadline=None)
@given(reductions())
def test_reduced_mass_matrix_is_the_principal_submatrix(case) -> None:
    robot, q_ref, locked = case
    reduced = lock_joints(robot, locked, q_ref)
    q_idx, v_idx = _kept(robot, locked)
    assert reduced.joint_names == tuple(n for n in robot.joint_names if n not in locked)
    D_full = mass_matrix(robot, q_ref)
    D_red = mass_matrix(reduced, q_ref[q_idx])
    tol = sum_rtol(len(robot.bodies))
    err = rel_err(D_red, D_full[np.ix_(v_idx, v_idx)], floor=float(np.linalg.norm(D_full)))
    record("lock_joints_mass_matrix", err, tol)
    assert err <= tol


@settings(max_examples=150, deadline=None)
@given(reductions())
def test_reduced_gravity_is_the_subvector(case) -> None:
    robot, q_ref, locked = case
    reduced = lock_joints(robot, locked, q_ref)
    q_idx, v_idx = _kept(robot, locked)
    g_full = gravity_vector(robot, q_ref)
    g_red = gravity_vector(reduced, q_ref[q_idx])
    tol = sum_rtol(len(robot.bodies))
    err = rel_err(g_red, g_full[v_idx], floor=_force_scale(robot, q_ref))
    record("lock_joints_gravity", err, tol)
    assert err <= tol
    assert reduced.mass == pytest.approx(robot.mass, rel=tol)


@settings(max_examples=60, deadline=None)
@given(reductions())
def test_frames_keep_their_world_pose(case) -> None:
    robot, q_ref, locked = case
    reduced = lock_joints(robot, locked, q_ref)
    q_idx, _ = _kept(robot, locked)
    assert reduced.link_names == robot.link_names
    tol = sum_rtol(len(robot.bodies))
    for name in robot.link_names:
        full = link_pose(robot, q_ref, name)
        red = link_pose(reduced, q_ref[q_idx], name)
        assert rel_err(red, full, floor=1.0) <= tol, name


@settings(max_examples=40, deadline=None)
@given(reductions())
def test_locking_nothing_returns_an_equal_model(case) -> None:
    robot, q_ref, _ = case
    same = lock_joints(robot, [], q_ref)
    assert same.joint_names == robot.joint_names
    assert same.floating_base == robot.floating_base
    for a, b in zip(same.bodies, robot.bodies, strict=True):
        assert (a.name, a.mass, a.links) == (b.name, b.mass, b.links)
        np.testing.assert_array_equal(a.com, b.com)
        np.testing.assert_array_equal(a.inertia, b.inertia)
    for a, b in zip(same.joints, robot.joints, strict=True):
        assert (a.name, a.kind, a.parent, a.child) == (b.name, b.kind, b.parent, b.child)
        np.testing.assert_array_equal(a.placement, b.placement)
    for a, b in zip(same.frames, robot.frames, strict=True):
        assert (a.name, a.body) == (b.name, b.body)
        np.testing.assert_array_equal(a.placement, b.placement)
    np.testing.assert_array_equal(same.armature, robot.armature)
    assert same.findings == robot.findings


def _chain() -> Robot:
    from mtr_dyn import robot_from_urdf_text

    links = "".join(
        f'<link name="l{i}"><inertial><mass value="1"/><origin xyz="0.1 0 0"/>'
        f'<inertia ixx="0.01" iyy="0.02" izz="0.03" ixy="0" ixz="0" iyz="0"/></inertial></link>'
        for i in range(4)
    )
    joints = "".join(
        f'<joint name="j{i}" type="revolute"><parent link="l{i - 1}"/><child link="l{i}"/>'
        f'<origin xyz="0.3 0 0"/><axis xyz="0 0 1"/>'
        f'<limit lower="-3" upper="3" effort="1" velocity="1"/></joint>'
        for i in range(1, 4)
    )
    return robot_from_urdf_text(f'<robot name="c">{links}{joints}</robot>', armature={"j2": 0.5})


def test_armature_of_locked_joints_is_dropped() -> None:
    robot = _chain()
    reduced = lock_joints(robot, ["j2"], np.zeros(3))
    assert reduced.joint_names == ("j1", "j3")
    np.testing.assert_array_equal(reduced.armature, [0.0, 0.0])
    assert [f.kind for f in reduced.findings][-1] == "joints_locked"
    # The locked child's body is merged: 2 kg at the parent, its links listed there.
    assert reduced.bodies[1].links == ("l1", "l2")
    assert reduced.bodies[1].mass == 2.0


def test_locking_every_joint_of_a_fixed_base_is_refused() -> None:
    from mtr_dyn import ModelError

    with pytest.raises(ModelError, match="joints: locking all 3 joints"):
        lock_joints(_chain(), ["j1", "j2", "j3"], np.zeros(3))


def test_unknown_joint_name_is_a_clear_error() -> None:
    robot = _chain()
    with pytest.raises(UnknownNameError, match="'j22'.*j2"):
        lock_joints(robot, ["j22"], np.zeros(3))
    # One name given as a string is a name, not its letters.
    assert lock_joints(robot, "j1", np.zeros(3)).joint_names == ("j2", "j3")


@pytest.mark.parametrize(
    "q_ref, match",
    [
        (np.zeros(2), "q_ref"),
        (np.array([0.0, np.nan, 0.0]), "q_ref"),
        (np.zeros((2, 3)), "one configuration"),
        ("abc", "q_ref"),
    ],
)
def test_bad_q_ref_is_a_state_error(q_ref, match) -> None:
    with pytest.raises(StateError, match=match):
        lock_joints(_chain(), ["j1"], q_ref)


# ------------------------------------------------------------ against Pinocchio --
@pytest.mark.parametrize("name, lock", [("talos_arm", (1, 3, 5)), ("panda", (2, 7, 8))])
def test_same_mass_matrix_as_pinocchio_build_reduced_model(name, lock) -> None:
    pin = pytest.importorskip("pinocchio")
    pytest.importorskip("example_robot_data")
    from mtr_dyn import load

    robot = load(name).replace(armature=None)  # the plain URDF model below has none
    rng = np.random.default_rng(3)
    lo = np.array([max(j.lower, -3.0) for j in robot.joints])
    hi = np.array([min(j.upper, 3.0) for j in robot.joints])
    q_ref = rng.uniform(lo, hi)
    locked = [robot.joints[i].name for i in lock]
    reduced = lock_joints(robot, locked, q_ref)

    from mtr_dyn.io.registry import robot_record

    model = pin.buildModelFromUrdf(str(robot_record(name).urdf_path), mimic=False)
    q_pin = np.zeros(model.nq)
    for j, joint in enumerate(robot.joints):
        jm = model.joints[model.getJointId(joint.name)]
        q_pin[jm.idx_q] = q_ref[j]
    red_model = pin.buildReducedModel(model, [model.getJointId(n) for n in locked], q_pin)
    names = list(reduced.joint_names)
    iv = [red_model.joints[red_model.getJointId(n)].idx_v for n in names]
    q_red = q_ref[[robot.joint_index(n) for n in names]]
    q_red_pin = np.zeros(red_model.nq)
    for n, x in zip(names, q_red, strict=True):
        q_red_pin[red_model.joints[red_model.getJointId(n)].idx_q] = x
    D_pin = pin.crba(red_model, red_model.createData(), q_red_pin)
    D_pin = np.triu(D_pin) + np.triu(D_pin, 1).T
    D_ours = mass_matrix(reduced, q_red)
    # Two implementations of the same sums on a 7-9 body chain: sum_rtol per body.
    tol = sum_rtol(len(robot.bodies))
    err = rel_err(D_ours, D_pin[np.ix_(iv, iv)])
    record(f"lock_joints_vs_pinocchio_{name}", err, tol)
    assert err <= tol
    g_pin = pin.computeGeneralizedGravity(red_model, red_model.createData(), q_red_pin)
    assert rel_err(gravity_vector(reduced, q_red), g_pin[iv]) <= tol


def test_drop_subtrees_removes_the_bodies_below() -> None:
    from mtr_dyn.model.reduction import drop_subtrees

    robot = _chain()
    cut = drop_subtrees(robot, ["j2"])
    assert cut.joint_names == ("j1",)  # j3 hangs below j2: gone with it
    assert [b.name for b in cut.bodies] == ["l0", "l1"]
    assert cut.link_names == ("l0", "l1")
    assert cut.mass == 2.0  # removed, not merged
    np.testing.assert_array_equal(cut.armature, [0.0])
    assert cut.findings[-1].kind == "subtrees_dropped"
    # One link left: I_zz + m d² = 0.03 + 1 · 0.1² about the joint axis.
    assert mass_matrix(cut, [0.4])[0, 0] == pytest.approx(0.04, rel=1e-15)
    with pytest.raises(UnknownNameError):
        drop_subtrees(robot, ["nope"])
