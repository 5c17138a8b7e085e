"""Our MJCF reader against MuJoCo's own compile of the same files.

Each file of tests/data/mjcf covers a group of features (see its comment); the
gymnasium models are checked when gymnasium is installed. Compared: every body
frame at qpos0 and at random qpos (MuJoCo's xpos/xmat after mj_forward), the mass
matrix (mj_fullM, armature included, mapped to our v), body masses, centres of mass
and inertias in the MJCF body frames, armature, damping, limits and gravity.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from helpers.paths import TESTS

from mtr_dyn import ModelError
from mtr_dyn.io.mjcf.reader import load_mjcf, robot_from_mjcf_text

mujoco = pytest.importorskip("mujoco")

from helpers.mjcf_compare import (  # noqa: E402
    body_frame_name,
    compare,
    compare_written_out,
    joint_addresses,
    joint_name,
    mj_model,
)

DATA = TESTS / "data" / "mjcf"
FILES = sorted(DATA.glob("*.xml")) + [DATA / "nested_include" / "main.xml",
                                     DATA / "sibling" / "main.xml",
                                     DATA / "attach" / "main.xml"]
BALL = sorted((DATA / "ball").glob("*.xml"))

# Both sides compute the same closed forms in float64; 1e-10 is the bar (the
# measured differences are below 1e-15).
TOL = 1e-10


def _gymnasium_files() -> list[Path]:
    try:
        import gymnasium
    except ImportError:
        return []
    return sorted((Path(gymnasium.__file__).parent / "envs/mujoco/assets").glob("*.xml"))


def _dm_control_files() -> tuple[list[Path], list[Path]]:
    """dm_control's suite: (files the reader takes, files it refuses by design)."""
    try:
        import dm_control
    except ImportError:
        return [], []
    files = sorted((Path(dm_control.__file__).parent / "suite").glob("*.xml"))
    return ([p for p in files if p.name not in DM_CONTROL_REFUSED],
            [p for p in files if p.name in DM_CONTROL_REFUSED])


# dog (bones weighed from .stl meshes) and quadruped (beside a free ball) are read as
# forests; lqr.xml is a template dm_control fills in at run time (no joint).
DM_CONTROL_REFUSED = {"lqr.xml": "no joint"}
GYM = _gymnasium_files()
DMC, DMC_REFUSED = _dm_control_files()
ALL = FILES + BALL + GYM + DMC
CORE = FILES + BALL + GYM + DMC


def _id(p: object) -> str:
    return p.name if isinstance(p, Path) else str(p)


@pytest.mark.filterwarnings("ignore")
@pytest.mark.parametrize("path", CORE, ids=_id)
def test_core_frames_and_mass_matrix_match_mujoco(path: Path) -> None:
    """mtr_dyn.link_pose, mass_matrix and gravity_vector on the model read, against
    MuJoCo (xpos/xmat, mj_fullM, qfrc_bias at zero velocity)."""
    errs = compare(path, np.random.default_rng(7), samples=4)
    assert errs["frame"] < TOL
    assert errs["M"] < TOL
    assert errs["g"] < TOL
    assert errs["mass"] < TOL


@pytest.mark.filterwarnings("ignore")
@pytest.mark.parametrize("path", ALL, ids=_id)
def test_model_written_out_matches_mujoco(path: Path) -> None:
    """The model's placements, axes, inertias and armature alone (frames chained and D
    summed in the test, no core kinematics) against MuJoCo: ball joints included."""
    errs = compare_written_out(path, np.random.default_rng(11), samples=4)
    assert errs["frame"] < TOL  # bodies and named sites
    assert errs["M"] < TOL


def _single_bodies(robot, m):
    """(our body, MuJoCo body id) for bodies that hold exactly one MJCF body."""
    names = {body_frame_name(m, i): i for i in range(m.nbody)}
    for b, body in enumerate(robot.bodies):
        if body.links == (body.name,) and body.name in names and (b > 0 or robot.floating_base):
            yield b, names[body.name]


@pytest.mark.filterwarnings("ignore")
@pytest.mark.parametrize("path", ALL, ids=_id)
def test_body_inertias_match_mujoco(path: Path) -> None:
    """Mass, com and inertia of each body, in the MJCF body frame (ipos, iquat, inertia)."""
    robot, m = load_mjcf(path), mj_model(path)
    checked = 0
    for b, i in _single_bodies(robot, m):
        body = robot.bodies[b]
        X = robot.frame(body.name).placement  # MJCF body frame in our body frame
        R, p = X[:3, :3], X[:3, 3]
        com = R.T @ (body.com - p)
        inertia = R.T @ body.inertia @ R
        q = m.body_iquat[i]
        Ri = np.empty(9)
        mujoco.mju_quat2Mat(Ri, q)
        Ri = Ri.reshape(3, 3)
        expected = Ri @ np.diag(m.body_inertia[i]) @ Ri.T
        assert abs(body.mass - m.body_mass[i]) < TOL * max(1.0, m.body_mass[i])
        assert np.max(np.abs(com - m.body_ipos[i])) < TOL
        assert np.max(np.abs(inertia - expected)) < TOL * max(1.0, np.max(expected))
        checked += 1
    assert checked > 0


@pytest.mark.filterwarnings("ignore")
@pytest.mark.parametrize("path", ALL, ids=_id)
def test_joint_parameters_match_mujoco(path: Path) -> None:
    robot, m = load_mjcf(path), mj_model(path)
    names = [joint_name(m, j) for j in range(m.njnt)]
    addr = joint_addresses(robot, m)  # a forest's slides and ball: on the free joint's
    sprung = {f.detail.split("'")[1] for f in robot.findings if f.kind == "ignored_springdamper"}
    for k, joint in enumerate(robot.joints):
        dof, row = addr[joint.name][1], robot.v_index(k)
        n = joint.nv
        if joint.name not in names or m.jnt_type[names.index(joint.name)] == 0:
            # a forest's free joint (mjJNT_FREE = 0): no damping, no range (MuJoCo's)
            assert np.allclose(robot.armature[row:row + n], m.dof_armature[dof:dof + n],
                               atol=1e-15)
            assert joint.damping == 0.0 and np.isinf(joint.lower) and np.isinf(joint.upper)
            continue
        j = names.index(joint.name)
        if not np.any(m.actuator_armature):  # else: checked through D (written-out test)
            assert np.allclose(robot.armature[row:row + n], m.dof_armature[dof:dof + n],
                               atol=1e-15)
        if joint.name not in sprung:  # springdamper: MuJoCo's damping from D(qpos0)
            assert joint.damping == pytest.approx(m.dof_damping[dof], abs=1e-15)
        if m.jnt_limited[j] and joint.kind != "ball":  # ball ranges: ignored, a finding
            assert (joint.lower, joint.upper) == pytest.approx(tuple(m.jnt_range[j]), abs=1e-14)
        else:
            assert np.isinf(joint.lower) and np.isinf(joint.upper)
        if m.jnt_actfrclimited[j]:  # the actuators' force bound at the joint: its effort
            assert joint.effort == pytest.approx(np.max(np.abs(m.jnt_actfrcrange[j])), abs=1e-14)
        else:
            assert joint.effort == math.inf
    if robot.floating_base:
        free = [j for j in range(m.njnt) if m.jnt_type[j] == mujoco.mjtJoint.mjJNT_FREE][0]
        dof = m.jnt_dofadr[free]
        assert np.allclose(robot.armature[:6], m.dof_armature[dof:dof + 6], atol=1e-15)
    # <flag gravity="disable"> keeps opt.gravity and sets a disable flag: g is then zero
    off = m.opt.disableflags & mujoco.mjtDisableBit.mjDSBL_GRAVITY
    assert np.allclose(robot.gravity, 0.0 if off else m.opt.gravity, atol=1e-15)


@pytest.mark.parametrize(
    ("attrs", "effort"),
    [('actuatorfrcrange="-3 2"', 3.0), ('actuatorfrcrange="1 -2"', math.inf),
     ('actuatorfrcrange="0 0"', math.inf), ('actuatorfrclimited="false" '
                                             'actuatorfrcrange="-3 2"', math.inf), ("", math.inf)],
)
def test_actuator_force_range_is_the_effort_as_mujoco_limits_it(attrs: str, effort: float) -> None:
    """MuJoCo's own decision (jnt_actfrclimited) is the reference: an inverted or empty
    range under "auto" leaves the joint unlimited."""
    text = f'<mujoco><worldbody><body><joint {attrs}/><geom size=".1"/></body></worldbody></mujoco>'
    m = mujoco.MjModel.from_xml_string(text)
    assert bool(m.jnt_actfrclimited[0]) == (effort != math.inf)
    assert robot_from_mjcf_text(text).joints[0].effort == effort


@pytest.mark.parametrize("attrs", ['actuatorfrclimited="true" actuatorfrcrange="1 -2"',
                                   'actuatorfrclimited="true"'])
def test_actuator_force_range_mujoco_refuses_is_refused(attrs: str) -> None:
    text = f'<mujoco><worldbody><body><joint {attrs}/><geom size=".1"/></body></worldbody></mujoco>'
    with pytest.raises(ValueError, match="actfrcrange"):
        mujoco.MjModel.from_xml_string(text)
    with pytest.raises(ModelError, match="actuatorfrcrange.*MuJoCo refuses"):
        robot_from_mjcf_text(text)
    off = text.replace("<mujoco>", '<mujoco><compiler autolimits="false"/>')
    with pytest.raises(ModelError, match="autolimits='false'.*MuJoCo refuses"):
        robot_from_mjcf_text(off.replace('actuatorfrclimited="true" ', "").replace(
            'actuatorfrclimited="true"', 'actuatorfrcrange="-1 1"'))


def test_features_are_what_the_files_say() -> None:
    """The hand-written files really exercise what they claim (so the comparisons mean it)."""
    r = load_mjcf(DATA / "frames_degree.xml")
    assert r.joint_names == ("j_slide", "j_hinge", "j_upper", "j_lower", "j_frame", "j_second")
    assert [b.name for b in r.bodies][:3] == ["world", "base__j_slide", "base"]
    assert r.bodies[r.joint_index("j_upper") + 1].links == ("upper", "welded")
    assert {"world_site", "base_site", "frame_site", "welded"} <= set(r.link_names)
    # the hinge anchor is off the axis: our body frame sits on the axis, not at the origin
    assert np.linalg.norm(r.frame("base").placement[:3, 3]) > 0.1
    assert r.joints[r.joint_index("j_second")].parent == 0  # a second tree on the world
    f = load_mjcf(DATA / "free_base.xml")
    assert f.floating_base and f.bodies[0].name == "torso"
    assert [x.kind for x in f.findings] == ["static_body_dropped"]
    assert f.armature[:6].tolist() == [0.0] * 6  # <freejoint> takes no default armature
    t = load_mjcf(DATA / "free_joint_type.xml")
    assert t.armature[:6].tolist() == [0.3] * 6  # <joint type="free"> does
    w = load_mjcf(DATA / "forest.xml")  # two free bodies beside an arm: a forest
    assert not w.floating_base and w.bodies[0].name == "world"
    assert [w.joints[i].kind for i in range(2, 6)] == ["prismatic"] * 3 + ["ball"]
    assert w.joint_names[6:10] == ("box_root::x", "box_root::y", "box_root::z", "box_root")
    assert "box:x" in w.link_names and w.frame("box:x").body == 0  # the file's body, welded
    assert w.armature[2:8].tolist() == [0.1] * 6  # a free joint's armature on all six dofs


def _err(text: str, file: str = "model.xml") -> ModelError:
    with pytest.raises(ModelError) as info:
        robot_from_mjcf_text(text, file=file)
    return info.value


def _world(body: str, head: str = "") -> str:
    return f"<mujoco>{head}<worldbody>{body}</worldbody></mujoco>"


ARM = '<body name="arm"><joint name="j"/>{}</body>'


@pytest.mark.parametrize(
    ("text", "element", "value", "words"),
    [
        (_world(ARM.format('<geom type="box" size="0.1 0.1"/>')), "<body name='arm'>/<geom #0>",
         "0.1 0.1", "positive sizes"),
        (_world(ARM.format('<geom size="0.1" density="1e999"/>')), "<geom #0>", "1e999",
         "not finite"),
        (_world(ARM.format('<geom size="0.1" class="nope"/>')), "<geom #0>", "nope",
         "names no <default class>"),
        (_world(ARM.format('<geom size="0.1"/>'), '<default><geom density="１"/></default>'),
         "density from <default class='main'>/<geom>", "１", "not numeric"),
        (_world(ARM.format('<geom size="0.1" quat="1 0 0 0" euler="0 0 1"/>')), "<geom #0>",
         ["1 0 0 0", "0 0 1"], "several orientations"),
        (_world('<body name="b"><joint name="h" axis="0 0 0"/><geom size="1"/></body>'),
         "<joint name='h'>", "0 0 0", "zero length"),
        (_world('<body name="b"><joint name="h" range="1 -1"/><geom size="1"/></body>'),
         "<joint name='h'>", "1 -1", "lower < upper"),
        (_world('<body name="b"><joint name="h" type="planar"/><geom size="1"/></body>'),
         "<joint name='h'>", "planar", "not one of"),
        (_world('<body name="a"><joint/><geom size="1"/><body name="b"><freejoint name="f"/>'
                '<geom size="1"/></body></body>'), "<freejoint name='f'>", "f",
         "directly under"),
        (_world('<composite type="grid" count="2 2 1"/>'), "<composite>", "composite",
         "not supported"),
        (_world(ARM.format('<replicate><geom size="1"/></replicate>')), "<replicate>",
         None, "required attribute missing: 'count'"),  # MuJoCo's words
        (_world(ARM.format('<replicate count="2.5"><geom size="1"/></replicate>')),
         "<replicate>", "2.5", "expected an integer"),
        (_world(ARM.format('<attach model="m"/>')), "<attach>", "m", "needs a model folder"),
        (_world(ARM.format('<frame><joint name="fj"/></frame><geom size="1"/>')),
         "<frame>/<joint name='fj'>", None, "inside a <frame>"),
        (_world(ARM.format('<geom size="1"/>'), '<compiler angle="grad"/>'), "<compiler>",
         "grad", "not one of"),
        ("<robot name='x'/>", None, "robot", "expected <mujoco>"),
        (_world('<body name="a"><joint name="j"/><geom size="1"/></body>'
                '<body name="b"><joint name="j"/><geom size="1"/></body>'), "<joint name='j'>",
         "j", "repeated name 'j' in joint"),  # MuJoCo 4.0.1's words
        (_world(ARM.format('<geom type="capsule" fromto="0 0 0 1 0 0" size="1e-200"/>')),
         "<geom #0>", "1e-200", "too small or too large"),
        (_world(ARM.format('<geom size="1" pos="1e200 0 0"/><geom size="1"/>')),
         "<body name='arm'>", pytest.approx(2 * 4 / 3 * math.pi * 1000), "overflows"),
        (_world(ARM.format('<inertial mass="1e300" pos="0 0 0" diaginertia="1 1 1"/>')),
         "<body name='arm'>", 1e300, "overflows"),
    ],
)
def test_bad_input_names_file_element_and_value(text, element, value, words) -> None:
    err = _err(text)
    assert err.file == "model.xml"
    if element is not None:
        assert element in err.element
    assert err.value == value
    assert words in str(err)


def test_a_missing_mesh_file_is_refused_naming_file_element_and_path() -> None:
    """The moving body's inertia needs the mesh (issue 21: computed, no longer refused)."""
    path = DATA / "bad" / "mesh.xml"
    with pytest.raises(ModelError) as info:
        load_mjcf(path)
    err = info.value
    assert err.file == str(path) and err.element == "<asset>/<mesh name='m'>"
    assert err.value == "m.stl" and "is not found" in str(err)
    assert str(DATA / "bad" / "m.stl") in str(err) and "<geom name='shell'>" in str(err)


@pytest.mark.parametrize(("name", "reason"), [
    ("escape.xml", "<option> is not allowed in <worldbody>"),  # ../ is read, as MuJoCo
    ("absolute.xml", "not well-formed XML"),  # /etc/passwd is read, and is no XML
])
def test_include_outside_the_model_folder_is_read_and_refused_as_mujoco(
    name: str, reason: str
) -> None:
    """MuJoCo 4.0.1 opens both includes and refuses the result: "Schema violation:
    unrecognized element 'option'", "XML parse error"."""
    with pytest.raises(ModelError, match=reason):
        load_mjcf(DATA / "bad" / name)
    with pytest.raises(ValueError):
        mj_model(DATA / "bad" / name)


def test_include_cycle_and_errors_name_the_included_file() -> None:
    with pytest.raises(ModelError, match="'cycle.xml' already included"):
        load_mjcf(DATA / "bad" / "cycle.xml")
    with pytest.raises(ModelError) as info:
        load_mjcf(DATA / "bad" / "includes_bad_part.xml")
    assert info.value.file == str((DATA / "bad" / "part.xml").resolve())
    assert info.value.value == "0 0 x"


def test_nested_include_is_found_beside_the_including_file() -> None:
    r = load_mjcf(DATA / "nested_include" / "main.xml")
    assert r.joint_names == ("ja", "jb")


def test_include_from_text_needs_a_folder() -> None:
    err = _err(_world('<include file="x.xml"/>'))
    assert "needs a model folder" in str(err) and err.value == "x.xml"


def test_tendons_and_equalities_are_findings() -> None:
    text = ('<mujoco><worldbody><body name="b"><joint name="j"/><geom size="1"/></body>'
            '</worldbody><tendon><fixed name="t"><joint joint="j" coef="1"/></fixed></tendon>'
            '<equality><joint joint1="j"/></equality></mujoco>')
    kinds = [f.kind for f in robot_from_mjcf_text(text).findings]
    assert kinds == ["ignored_tendon", "ignored_equality"]


def test_gravity_option_flag_and_argument() -> None:
    body = '<body name="b"><joint name="j"/><geom size="1"/></body>'
    r = robot_from_mjcf_text(_world(body, '<option gravity="0 0 -1"/>'))
    assert r.gravity.tolist() == [0, 0, -1]
    r = robot_from_mjcf_text(_world(body, '<option><flag gravity="disable"/></option>'))
    assert r.gravity.tolist() == [0, 0, 0]
    r = robot_from_mjcf_text(_world(body), gravity=(1.0, 2.0, 3.0))
    assert r.gravity.tolist() == [1, 2, 3]


def test_ball_joints_are_read_as_ball_joints() -> None:
    r = load_mjcf(DATA / "ball" / "ball_arm.xml")
    assert [j.kind for j in r.joints] == ["ball", "revolute", "ball"]
    assert [b.name for b in r.bodies] == ["world", "upper", "lower__elbow_hinge", "lower"]
    assert (r.nq, r.nv) == (9, 7)
    assert r.armature[:3].tolist() == [0.1] * 3
    assert [f.kind for f in r.findings] == ["ignored_ball_range"]
    assert all(np.isinf([j.lower, j.upper]).all() for j in r.joints)


def test_actuator_armature_enters_d_as_armature_times_gear_squared() -> None:
    """Read: joint 0.1 + motor 0.4 · 2²; slide 0.2 · 3² (class geared) + 0.05."""
    r = load_mjcf(DATA / "ball" / "actuators.xml")
    assert r.armature.tolist() == pytest.approx([0.1 + 1.6, 1.8 + 0.05, 0, 0, 0], abs=1e-15)


@pytest.mark.parametrize(
    ("section", "value", "words"),
    [
        ('<actuator><motor name="m" joint="b" armature="0.3"/></actuator>', "0.3",
         "joint 'b' is not supported"),
        ('<actuator><motor name="m" site="s" armature="0.3"/></actuator>', "0.3",
         "tendon, site or body"),
        ('<tendon><fixed name="t" armature="0.2"><joint joint="j" coef="1"/></fixed></tendon>',
         "0.2", "tendon armature"),
    ],
)
def test_armature_that_is_not_per_dof_is_refused(section: str, value: str, words: str) -> None:
    text = ('<mujoco><worldbody><body name="a"><joint name="j"/><geom size="1"/><site name="s"/>'
            '<body name="c"><joint name="b" type="ball"/><geom size="1"/></body></body>'
            f'</worldbody>{section}</mujoco>')
    err = _err(text)
    assert err.file == "model.xml" and err.value == value and words in str(err)
    assert "name=" in err.element


def test_a_rotation_after_a_ball_joint_is_refused_as_mujoco_does() -> None:
    err = _err(_world('<body name="b"><joint name="s" type="ball"/><joint name="h"/>'
                      '<geom size="1"/></body>'))
    assert "<joint name='h'>" in err.element and err.value == "hinge"
    assert "follows a ball" in str(err)


@pytest.mark.parametrize("path", DMC_REFUSED, ids=_id)
def test_dm_control_models_refused_say_why(path: Path) -> None:
    with pytest.raises(ModelError, match=DM_CONTROL_REFUSED[path.name]) as info:
        load_mjcf(path)
    assert info.value.file == str(path)


@pytest.mark.parametrize(
    ("text", "element", "value"),
    [
        (_world('<body name="b"><joint name="j" armture="0.1"/><geom size="1"/></body>'),
         "<joint name='j'>", "0.1"),
        (_world(ARM.format('<geom size="1"/>'), '<default><geom dnsity="5"/></default>'),
         "<default class='main'>/<geom>", "5"),
        (_world(ARM.format('<geom size="1"/>'), '<default><joint name="x"/></default>'),
         "<default class='main'>/<joint>", "x"),
        (_world('<body name="b" poss="1 0 0"><joint name="j"/><geom size="1"/></body>'),
         "<body name='b'>", "1 0 0"),
        (_world(ARM.format('<geom size="1"/>'), '<option gravty="0 0 -1"/>'), "<option>",
         "0 0 -1"),
    ],
)
def test_unknown_attributes_are_refused_not_dropped(text, element, value) -> None:
    err = _err(text)
    assert err.element == element and err.value == value and "has no attribute" in str(err)


def _mujoco_schema() -> dict[str, set[str]]:
    """Element path -> attributes, parsed from mujoco.mj_printSchema's text."""
    import re

    paths: dict[str, set[str]] = {}
    stack: list[tuple[int, str]] = []
    current: set[str] = set()
    for line in mujoco.mj_printSchema(False, False).splitlines():
        m = re.match(r"^(\s*)(\S+) \(.\)\s*(.*)$", line)
        if m:
            indent = len(m.group(1))
            while stack and stack[-1][0] >= indent:
                stack.pop()
            stack.append((indent, m.group(2)))
            current = paths.setdefault("/".join(n for _, n in stack), set())
            current.update(m.group(3).split())
        elif line.strip():
            current.update(line.split())
    return paths


def test_attribute_lists_are_the_installed_mujocos() -> None:
    """The reader's lists equal the schema of the MuJoCo installed (a new MuJoCo with new
    attributes makes this fail, so the lists are looked at again)."""
    from mtr_dyn.io.mjcf.schema import ATTRIBUTES

    schema = _mujoco_schema()
    where = {"compiler": "mujoco/compiler", "option": "mujoco/option",
             "flag": "mujoco/option/flag", "body": "mujoco/(world)body"}
    for tag in ("compiler", "option", "flag", "body", "inertial", "joint", "freejoint", "geom",
                "site"):
        path = where.get(tag, f"mujoco/(world)body/{tag}")
        assert set(ATTRIBUTES[tag]) == schema[path], tag


def test_settotalmass_with_dropped_static_bodies_is_refused() -> None:
    text = ('<mujoco><compiler settotalmass="3"/><worldbody><body name="post"><geom size="1"/>'
            '</body><body name="b"><freejoint/><geom size="1"/></body></worldbody></mujoco>')
    err = _err(text)
    assert err.element == "<compiler>" and err.value == 3.0 and "settotalmass" in str(err)


#: Reading 4x the bodies may cost at most 6x the time: linear growth gives 4x, the old
#: quadratic scan 16x.
GROWTH_MAX = 6.0


def _chain(folder: Path, n: int, per: int = 450) -> Path:
    """A chain of ``n`` bodies, ``per`` to a file (each file under MuJoCo's depth limit),
    each file including the next inside its innermost body."""
    files, left = (n + per - 1) // per, n
    for k in range(files):
        m = min(per, left)
        left -= m
        inner = f'<include file="c{k + 1}.xml"/>' if k < files - 1 else ""
        body = '<body pos="0 0 0.1"><joint axis="0 1 0"/><geom size="0.01" mass="0.1"/>'
        (folder / f"c{k}.xml").write_text(f"<mujoco>{body * m}{inner}{'</body>' * m}</mujoco>")
    main = folder / "main.xml"
    main.write_text('<mujoco><worldbody><include file="c0.xml"/></worldbody></mujoco>')
    return main


def _read_time(path: Path) -> tuple[float, int]:
    import time

    start = time.process_time()
    robot = load_mjcf(path)
    return time.process_time() - start, len(robot.bodies)


def test_reading_cost_grows_linearly_in_the_bodies(tmp_path: Path) -> None:
    small, large = tmp_path / "small", tmp_path / "large"
    small.mkdir()
    large.mkdir()
    t_small, n_small = _read_time(_chain(small, 1000))
    t_large, n_large = _read_time(_chain(large, 4000))
    assert (n_small, n_large) == (1001, 4001)
    assert t_large < GROWTH_MAX * t_small


def test_a_10000_body_chain_across_23_files_reads(tmp_path: Path) -> None:
    """Nested past any recursion limit across includes; its time (the issue's 5 s bar)
    is measured in benchmarks/bench_reader.py, against MuJoCo's compile."""
    robot = load_mjcf(_chain(tmp_path, 10_000))
    assert len(robot.bodies) == 10_001 and robot.nv == 10_000


def test_a_chain_across_files_matches_mujoco(tmp_path: Path) -> None:
    """The same chain layout, 600 bodies in two files, against MuJoCo's compile."""
    errs = compare(_chain(tmp_path, 600), np.random.default_rng(5), samples=1)
    assert errs["frame"] < TOL and errs["M"] < TOL and errs["mass"] < TOL


def test_frames_nested_past_the_recursion_limit_across_includes(tmp_path: Path) -> None:
    """Each file is under MuJoCo's depth limit; the expanded tree (1,350 nested frames)
    is far deeper than Python's recursion limit: read, with no RecursionError."""
    for k in range(3):
        inner = f'<include file="f{k + 1}.xml"/>' if k < 2 else '<geom size="0.1"/>'
        (tmp_path / f"f{k}.xml").write_text(
            "<mujoco>" + '<frame pos="0 0 0.001">' * 450 + inner + "</frame>" * 450
            + "</mujoco>")
    main = tmp_path / "main.xml"
    main.write_text('<mujoco><worldbody><body name="b"><joint name="j"/>'
                    '<include file="f0.xml"/></body></worldbody></mujoco>')
    errs = compare(main, np.random.default_rng(1), samples=1)
    assert errs["frame"] < TOL and errs["M"] < TOL and errs["mass"] < TOL


def test_boundmass_on_a_massless_body_in_a_frame_and_with_settotalmass_is_refused() -> None:
    inner = ('<body name="a"><joint name="j"/><geom size="0.1"/><frame pos="1 0 0">'
             '<body name="m"><joint name="k"/><body name="n"><geom size="0.1"/></body>'
             '</body></frame></body>')
    with pytest.raises(ModelError, match="inside a <frame>"):
        robot_from_mjcf_text(_world(inner).replace(
            "<worldbody>", '<compiler boundmass="0.1"/><worldbody>'), file="model.xml")
    with pytest.raises(ModelError, match="together with settotalmass"):
        robot_from_mjcf_text(_world(inner).replace(
            "<worldbody>", '<compiler boundmass="0.1" settotalmass="3"/><worldbody>'),
            file="model.xml")


@pytest.mark.parametrize(("value", "said"), [("0.01 1", True), ("0 0", False)])
def test_springdamper_damping_is_said_not_silently_dropped(value: str, said: bool) -> None:
    """MuJoCo makes a joint's damping from springdamper and the inertia at qpos0 (its
    dof_damping then differs from the attribute): ours keeps the attribute and says so;
    "0 0" (MuJoCo's default, off) says nothing."""
    text = _world(ARM.format('<geom size="0.1"/>').replace(
        '<joint name="j"/>', f'<joint name="j" damping="0.5" springdamper="{value}"/>'))
    robot = robot_from_mjcf_text(text)
    found = [f for f in robot.findings if f.kind == "ignored_springdamper"]
    assert bool(found) is said
    assert robot.joints[0].damping == 0.5
    if said:
        assert "'j'" in found[0].detail and value in found[0].detail
        m = mujoco.MjModel.from_xml_string(text)
        assert m.dof_damping[0] != 0.5  # what the finding says: MuJoCo's differs


def test_a_body_keeps_its_name_over_a_parents_site_of_that_name() -> None:
    """rodent's toe_L, humanoid_CMU's lwrist: the parent's site comes first in document
    order; the name is the body's frame, as MuJoCo's name lookup of a body finds it
    (the site, elsewhere, was taken: a Jacobian 5-8 % off MuJoCo's)."""
    import mtr_dyn

    text = _world('<body name="arm" pos="0 0 1"><joint name="j" axis="0 1 0"/>'
                  '<geom size="0.1"/><site name="tip" pos="0.3 0 0.2"/>'
                  '<body name="tip" pos="0.5 0 0"><joint name="k" axis="0 1 0"/>'
                  '<geom size="0.05"/></body></body>')
    robot = robot_from_mjcf_text(text)
    m = mujoco.MjModel.from_xml_string(text)
    d = mujoco.MjData(m)
    d.qpos[:] = [0.4, -0.7]
    mujoco.mj_kinematics(m, d)
    T = mtr_dyn.link_pose(robot, np.array([0.4, -0.7]), "tip")
    np.testing.assert_allclose(T[:3, 3], d.body("tip").xpos, atol=1e-14)
    found = [f.detail for f in robot.findings if f.kind == "duplicate_frame_name"]
    assert found == ["a second frame named 'tip' is not kept (the body of that name keeps it)"]


def test_model_files_lists_includes_and_meshes_not_the_main_file(tmp_path: Path) -> None:
    """:func:`model_files`: an ``<include>`` nested two deep and a mesh asset's file,
    resolved; the main file is not listed."""
    from helpers.meshes import box, write_stl

    from mtr_dyn.io.mjcf.reader import model_files

    sub = tmp_path / "parts"
    sub.mkdir()
    write_stl(sub / "box.stl", *box(0.1, 0.2, 0.3))
    (sub / "inner.xml").write_text(
        '<mujocoinclude><body name="b"><joint name="j" axis="0 1 0"/>'
        '<geom type="mesh" mesh="box"/></body></mujocoinclude>')
    (tmp_path / "outer.xml").write_text(
        '<mujocoinclude><include file="parts/inner.xml"/></mujocoinclude>')
    model = tmp_path / "m.xml"
    model.write_text(
        '<mujoco model="m"><asset><mesh name="box" file="parts/box.stl"/></asset>'
        '<worldbody><include file="outer.xml"/></worldbody></mujoco>')
    expected = sorted([(sub / "box.stl").resolve(), (sub / "inner.xml").resolve(),
                       (tmp_path / "outer.xml").resolve()])
    assert list(model_files(model)) == expected
    assert load_mjcf(model).nv == 1  # the same files make a model
