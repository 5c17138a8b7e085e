"""What Drake's MuJoCo parser (drake 1.51.1) reads differently from MuJoCo's compiler, on
the standard MJCF models, and the findings the check makes of it.

For every standard model that both load, the kinds of differences are exactly the
measured ones below, and where no joint is placed differently they explain the whole
disagreement: Drake given MuJoCo's inertias, gravity and armature agrees with MuJoCo.
The expected values come from the file or from MuJoCo's compiled model, not from the
module under test.
"""

from __future__ import annotations

import functools
import importlib.metadata as md

import numpy as np
import pytest

pytestmark = [
    pytest.mark.engines,
    pytest.mark.skipif(
        not (md.packages_distributions().get("gymnasium")
             and md.packages_distributions().get("dm_control")
             and md.packages_distributions().get("pydrake")),
        reason="the 'mjcf' extra (gymnasium, dm_control) or drake is not installed",
    ),
]

#: Two float64 engines on the same model agree to ~1e-15 (measured worst 1.5e-13 on
#: dm_control/swimmer's bias, whose bodies weigh ~1e-2 kg); a model difference is >1e-4.
CROSS_RTOL = 1e-10

#: Kinds of DrakeModelDifference per model (measured); every other model that both
#: engines load has none.
EXPECTED = {
    "gymnasium/half_cheetah": {"mass", "inertia"},  # settotalmass ignored
    "dm_control/cheetah": {"mass", "inertia"},  # settotalmass ignored
    "gymnasium/pusher": {"armature"},  # 0.04 on 4 joints no actuator drives
    "gymnasium/pusher_v5": {"armature"},
    "gymnasium/swimmer": {"armature"},  # 0.1 on the 3 root joints
    "dm_control/finger": {"gravity"},  # <flag gravity="disable"/> ignored
    "dm_control/fish": {"gravity", "joint placement"},  # + tail and fins: 2 joints
    "gymnasium/humanoid": {"joint placement"},  # bodies with several joints
    "gymnasium/humanoidstandup": {"joint placement"},
    "dm_control/humanoid": {"joint placement"},
    # + armature from a <default> two classes up, lost by Drake's parser
    "dm_control/humanoid_CMU": {"armature", "joint placement"},
    # a forest (torso and ball free): 0.01 on every leg joint, no actuator drives them;
    # the hips have two joints
    "dm_control/quadruped": {"armature", "joint placement"},
    # armature on both ball joints (a BallRpyJoint takes no actuator) and on the hinge
    "mtr_dyn/spherical_pendulums": {"armature"},
}
#: Models whose difference drake_with_mujoco_physics cannot remove: armature on a ball
#: joint, which Drake can hold only as an actuator's rotor inertia, on 1-dof joints.
BALL_ARMATURE = {"mtr_dyn/spherical_pendulums"}


def _sources():
    from mtr_dyn.validation.sources import mjcf_sources

    return {s.name: s for s in mjcf_sources()}


@functools.cache
def _engines(name: str):
    """(MuJoCo, Drake) of a standard model, or None when one of them refuses it."""
    from mtr_dyn.engines import EngineRefused
    from mtr_dyn.engines.drake.adapter import load_drake_mjcf
    from mtr_dyn.engines.mujoco.mjcf import load_mujoco_mjcf

    path = _sources()[name].urdf_path
    try:
        mj = load_mujoco_mjcf(path)
        return mj, load_drake_mjcf(path, joint_names=mj.joint_names)
    except EngineRefused:
        return None


def _differences(name: str):
    from mtr_dyn.engines.drake.mjcf_differences import drake_model_differences

    mj, dr = _engines(name)
    return drake_model_differences(mj, dr)


def _rel(a, b) -> float:
    a, b = np.asarray(a), np.asarray(b)
    return float(np.linalg.norm(a - b) / max(np.linalg.norm(a), 1e-300))


def _state(e, seed: int):
    rng = np.random.default_rng(seed)
    q, v = rng.normal(size=e.nq), rng.normal(size=e.nv)
    if e.floating_base:
        q[3:7] /= np.linalg.norm(q[3:7])
    k = 7 if e.floating_base else 0
    for n in e.layout.joint_nq:  # ball joints (a forest's free bodies): unit quaternions
        if n == 4:
            q[k:k + 4] /= np.linalg.norm(q[k:k + 4])
        k += n
    return q, v


@pytest.mark.parametrize("name", sorted(_sources()))
def test_kinds_of_differences_per_model(name):
    if _engines(name) is None:
        pytest.skip("MuJoCo or Drake refuses the model (its own finding)")
    assert {d.kind for d in _differences(name)} == EXPECTED.get(name, set())


@pytest.mark.parametrize("name", sorted(_sources()))
def test_mujoco_physics_explain_the_disagreement(name):
    """Without a placement difference, Drake given MuJoCo's inertias, gravity and
    armature agrees with MuJoCo on M, b and g; with one, it still does not."""
    from mtr_dyn.engines.drake.mjcf_differences import drake_with_mujoco_physics

    if _engines(name) is None:
        pytest.skip("MuJoCo or Drake refuses the model (its own finding)")
    mj, dr = _engines(name)
    fixed = drake_with_mujoco_physics(mj, mj.joint_names)
    worst = 0.0
    for seed in range(3):
        q, v = _state(mj, seed)
        worst = max(worst, _rel(mj.mass_matrix(q), fixed.mass_matrix(q)),
                    _rel(mj.bias_forces(q, v), fixed.bias_forces(q, v)),
                    _rel(mj.gravity(q), fixed.gravity(q)))
    if "joint placement" in EXPECTED.get(name, set()) or name in BALL_ARMATURE:
        assert worst > 1e-3
    else:
        assert worst < CROSS_RTOL


def test_settotalmass_is_ignored_half_cheetah():
    """MuJoCo rescales to <compiler settotalmass="14">; Drake keeps the geoms' masses."""
    mj, dr = _engines("gymnasium/half_cheetah")
    by = {(d.kind, d.where): d for d in _differences("gymnasium/half_cheetah")}
    torso = by["mass", "body 'torso'"]
    assert torso.mujoco == pytest.approx(6.25, abs=5e-3)
    assert torso.drake == pytest.approx(9.46, abs=5e-3)
    assert "settotalmass" in torso.why
    masses = [d for (kind, _), d in by.items() if kind == "mass"]
    assert len(masses) == 7  # every moving body
    assert sum(d.mujoco for d in masses) == pytest.approx(14.0, rel=1e-12)
    # One scale factor for every body: a rescaling, not a different geom volume.
    ratios = [d.drake / d.mujoco for d in masses]
    assert np.ptp(ratios) < 1e-9 * ratios[0]


def test_armature_without_actuator_pusher():
    mj, _ = _engines("gymnasium/pusher")
    diffs = _differences("gymnasium/pusher")
    joints = {d.where.split("'")[1]: d for d in diffs}
    assert set(joints) == {"obj_slidey", "obj_slidex", "goal_slidey", "goal_slidex"}
    for name, d in joints.items():
        assert d.mujoco == float(mj.model.dof_armature[mj.model.joint(name).dofadr[0]]) == 0.04
        assert d.drake == 0.0
        assert "no actuator drives this joint" in d.why
    assert {d.body for d in diffs} == {"object", "goal"}


def test_disabled_gravity_is_ignored_finger():
    (d,) = _differences("dm_control/finger")
    assert d.kind == "gravity" and d.body is None
    np.testing.assert_array_equal(d.mujoco, np.zeros(3))
    np.testing.assert_allclose(d.drake, [0.0, 0.0, -9.81])
    assert 'gravity="disable"' in d.why


def test_first_joints_of_a_body_in_the_parent_frame_humanoid():
    """In a body with several joints, Drake puts each joint but the last at its pos and
    axis in the parent's frame: exactly those joints differ, by the distance of the
    parent's origin from MuJoCo's axis line."""
    mj, _ = _engines("gymnasium/humanoid")
    m = mj.model
    expected = {
        m.joint(int(m.body_jntadr[b]) + k).name
        for b in range(m.nbody) if m.body_jntnum[b] > 1 and m.jnt_type[m.body_jntadr[b]] != 0
        for k in range(int(m.body_jntnum[b]) - 1)
    }
    diffs = {d.where.split("'")[1]: d for d in _differences("gymnasium/humanoid")}
    assert set(diffs) == expected
    assert all(d.kind == "joint placement" and "parent body's frame" in d.why
               for d in diffs.values())
    # right_shoulder1: pos 0, axis (2 1 1) in right_upper_arm (pos 0 -0.17 0.06 in the
    # torso); Drake's anchor is the torso origin, 0.1746 m from MuJoCo's axis line.
    off, axis = np.array([0.0, -0.17, 0.06]), np.array([2.0, 1.0, 1.0]) / np.sqrt(6.0)
    dist = np.linalg.norm(off - (off @ axis) * axis)
    d = diffs["right_shoulder1"]
    assert d.body == "right_upper_arm"
    assert d.amount == pytest.approx(dist, rel=1e-9)


@pytest.mark.parametrize("name", ["gymnasium/reacher", "dm_control/acrobot", "gymnasium/ant"])
def test_no_difference_where_drake_agrees(name):
    assert _differences(name) == []  # ant: its unnamed bodies are Drake's 'body<i>'


def test_armature_lost_through_nested_defaults(tmp_path):
    """Drake's parser drops an armature a joint inherits from a <default> two classes up
    (humanoid_CMU's 'main' > 'humanoid' > 'stiff_medium'); one class up it is kept."""
    from mtr_dyn.engines.drake.adapter import load_drake_mjcf
    from mtr_dyn.engines.drake.mjcf_differences import armature_differences
    from mtr_dyn.engines.mujoco.mjcf import load_mujoco_mjcf

    path = tmp_path / "nested.xml"
    path.write_text("""<mujoco model="nested">
  <default class="main"><joint armature="0.01"/>
    <default class="h"><default class="c"><joint damping="1"/></default></default>
  </default>
  <worldbody>
    <body name="a"><joint name="j1" axis="0 1 0"/><geom size="0.1" mass="1"/>
      <body name="b" pos="0 0 -1"><joint name="j2" class="c" axis="0 1 0"/>
        <geom size="0.1" mass="1"/></body>
    </body>
  </worldbody>
  <actuator><motor joint="j1" gear="2"/><motor joint="j2" gear="3"/></actuator>
</mujoco>""")
    mj = load_mujoco_mjcf(path)
    (d,) = armature_differences(mj, load_drake_mjcf(path))
    assert d.where == "joint 'j2' of body 'b'" and d.mujoco == 0.01 and d.drake == 0.0
    assert "<default>" in d.why


def test_the_armature_finding_names_the_actuators_drake_ignored(tmp_path):
    """A joint driven in MuJoCo by a <general> actuator: Drake's parser drops the
    actuator (it logs the tag as unsupported), so the armature is lost; the finding
    names that actuator, and never says "no actuator drives this joint" (which stays
    the reason for a joint with none, like j2 here)."""
    from mtr_dyn.engines.drake.adapter import load_drake_mjcf
    from mtr_dyn.engines.drake.mjcf_differences import armature_differences, drake_actuators
    from mtr_dyn.engines.mujoco.mjcf import load_mujoco_mjcf

    path = tmp_path / "general.xml"
    path.write_text("""<mujoco model="general">
  <worldbody>
    <body name="a"><joint name="j1" axis="0 1 0" armature="0.02"/><geom size="0.1" mass="1"/>
      <body name="b" pos="0 0 -1"><joint name="j2" axis="0 1 0" armature="0.03"/>
        <geom size="0.1" mass="1"/></body>
    </body>
  </worldbody>
  <actuator><general name="drive" joint="j1" gear="2"/></actuator>
</mujoco>""")
    mj = load_mujoco_mjcf(path)
    dr = load_drake_mjcf(path)
    assert int(mj.model.nu) == 1 and drake_actuators(dr.plant) == {}  # measured: dropped
    diffs = {d.where: d for d in armature_differences(mj, dr)}
    j1, j2 = diffs["joint 'j1' of body 'a'"], diffs["joint 'j2' of body 'b'"]
    assert (j1.mujoco, j1.drake, j2.mujoco, j2.drake) == (0.02, 0.0, 0.03, 0.0)
    assert "<general name='drive'>" in j1.why and "ignored by Drake's parser" in j1.why
    assert "no actuator drives" not in j1.why
    assert "no actuator drives this joint, in MuJoCo's model or Drake's" in j2.why


def test_check_reports_the_differences_as_findings():
    """The check names each difference as an engine_model_differs finding, with the body."""
    from mtr_dyn.validation.check import check_robot

    srcs = _sources()
    res = check_robot(srcs["gymnasium/half_cheetah"], samples=2)
    found = [f for f in res.findings
             if f.kind == "engine_model_differs" and f.detail.startswith("MuJoCo and Drake")]
    assert {f.body for f in found} == {"torso", "bthigh", "bshin", "bfoot", "fthigh",
                                        "fshin", "ffoot"}
    torso = next(f for f in found if f.body == "torso" and "mass" in f.detail)
    assert "MuJoCo 6.25" in torso.detail and "Drake 9.45" in torso.detail
    res = check_robot(srcs["dm_control/finger"], samples=2)
    grav = [f for f in res.findings if f.kind == "engine_model_differs"
            and f.detail.startswith("MuJoCo and Drake: gravity")]
    assert len(grav) == 1 and grav[0].body is None
    res = check_robot(srcs["gymnasium/humanoid"], samples=2)
    bodies = {f.body for f in res.findings if f.kind == "engine_model_differs"
              and f.detail.startswith("MuJoCo and Drake: joint placement")}
    assert bodies == {"lwaist", "right_thigh", "left_thigh", "right_upper_arm",
                      "left_upper_arm"}


def test_half_cheetahs_tie_is_broken_by_mujoco():
    """Ours and MuJoCo against Pinocchio and Drake (both ignore settotalmass): no
    majority, so MuJoCo's compiled model decides, and the vote names the two that
    differ from it: the engines whose parser findings say they read other masses."""
    from mtr_dyn.validation.check import check_robot

    res = check_robot(_sources()["gymnasium/half_cheetah"], samples=2)
    mass_readers = {
        f.detail.split(":")[0].removeprefix("MuJoCo and ").lower()
        for f in res.findings if f.kind == "engine_model_differs" and "mass" in f.detail
    }
    assert mass_readers == {"pinocchio", "drake"}
    mm = next(v for v in res.votes if v["quantity"] == "mass_matrix")
    assert mm["verdict"] == "reference_decides" and mm["reference"] == "mujoco"
    assert set(mm["minority"]) == mass_readers
    assert mm["text"].startswith(
        "MuJoCo's compiler defines MJCF: pinocchio and drake differ from it: mass_matrix")



def _split_joint_bodies(src, dst) -> None:
    """Write ``src`` to ``dst`` with each body of n > 1 joints as n nested bodies of one
    joint each: the outer one at the body's pos and orientation, the others at its
    origin, the innermost with the body's name, geoms and children. That is MuJoCo's
    meaning of several joints in one body, in a form Drake places right (the wrappers
    are massless: Drake allows that, MuJoCo refuses it)."""
    import xml.etree.ElementTree as ET

    tree = ET.parse(src)
    for body in list(tree.getroot().iter("body")):
        joints = [c for c in body if c.tag == "joint"]
        if len(joints) < 2 or body.get("name") is None:
            continue
        others = [c for c in body if c.tag != "joint"]
        for c in list(body):
            body.remove(c)
        name, childclass = body.get("name"), body.get("childclass")
        body.set("name", f"{name}__0")
        outer = body
        for k, joint in enumerate(joints[:-1]):
            outer.append(joint)
            inner_name = name if k == len(joints) - 2 else f"{name}__{k + 1}"
            outer = ET.SubElement(outer, "body", {"name": inner_name})
            if childclass:
                outer.set("childclass", childclass)
        outer.append(joints[-1])
        outer.extend(others)
    tree.write(dst)


@pytest.mark.parametrize("name", sorted(n for n, kinds in EXPECTED.items()
                                        if "joint placement" in kinds))
def test_one_joint_per_body_explains_the_placements(name, tmp_path):
    """The same file with each joint in a body of its own, read by Drake and given
    MuJoCo's inertias, gravity and armature, agrees with MuJoCo: the joint placements
    explain the rest of the disagreement."""
    from pathlib import Path

    from mtr_dyn.engines.drake.mjcf_differences import (
        drake_model_differences,
        drake_with_mujoco_physics,
    )

    mj, _ = _engines(name)
    src = Path(mj.urdf_path)
    if (src.parent / "common").is_dir():  # dm_control's <include file="./common/...">
        (tmp_path / "common").symlink_to(src.parent / "common")
    split = tmp_path / src.name
    _split_joint_bodies(src, split)
    fixed = drake_with_mujoco_physics(mj, mj.joint_names, drake_path=split)
    assert "joint placement" not in {d.kind for d in drake_model_differences(mj, fixed)}
    for seed in range(3):
        q, v = _state(mj, seed)
        assert _rel(mj.mass_matrix(q), fixed.mass_matrix(q)) < CROSS_RTOL
        assert _rel(mj.bias_forces(q, v), fixed.bias_forces(q, v)) < CROSS_RTOL
        assert _rel(mj.gravity(q), fixed.gravity(q)) < CROSS_RTOL
