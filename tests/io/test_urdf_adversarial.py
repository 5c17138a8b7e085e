"""Adversarial model input (issue 10, items 6, 7, 15, 16, 18, 20): deep trees, strict
numbers, xacro left-overs, broken mimics, encodings, and bad arguments.

Every refusal is a :class:`ModelError` that names the file, the element, the
attribute or argument, and the value; never a raw Python or numpy error.
"""

from __future__ import annotations

import math
import pickle
import tracemalloc

import numpy as np
import pytest

from mtr_dyn import link_pose
from mtr_dyn.errors import ModelError
from mtr_dyn.io.dh import DHRow, from_dh
from mtr_dyn.io.urdf import load_urdf, robot_from_urdf_text
from mtr_dyn.model.inertia import inertia_findings
from mtr_dyn.model.robot import Body, Joint, Robot

FILE = "adversarial.urdf"
# Poses of a 10,000-link chain are sums of 10,000 terms of size <= 1e-2 m; each
# product rounds by ~1e-16 relative, so 1e-9 m bounds the accumulated round-off.
CHAIN_ATOL = 1e-9
CHAIN_LINKS = 10_000
# Building a 10,000-body Robot allocates its frames index and a parent array; the
# old support tuples held n²/2 = 5e7 ints (~400 MB). 50 MB separates the two.
SUPPORTS_PEAK_BYTES = 50 * 1024 * 1024
# Longest acceptable one-line repr (panda's old repr was 9,149 characters).
MAX_REPR_CHARS = 300

INERTIAL = ('<inertial><mass value="1"/>'
            '<inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial>')
LIMIT = '<limit lower="-1" upper="1" effort="1" velocity="1"/>'


def doc(body: str, head: str = '<?xml version="1.0"?>', attrs: str = "") -> str:
    return f'{head}<robot name="r"{attrs}>{body}</robot>'


def link(name: str, inertial: str = INERTIAL) -> str:
    return f'<link name="{name}">{inertial}</link>'


def joint(name, parent, child, kind="revolute", extra=LIMIT, origin=""):
    return (f'<joint name="{name}" type="{kind}"><parent link="{parent}"/>'
            f'<child link="{child}"/>{origin}<axis xyz="0 0 1"/>{extra}</joint>')


def two_links(extra_joint: str = LIMIT, extra_links: str = "", extra_joints: str = "") -> str:
    return doc(link("base") + link("arm") + extra_links
               + joint("j1", "base", "arm", extra=extra_joint) + extra_joints)


def refused(text: str, *needles: str, file: str = FILE) -> ModelError:
    with pytest.raises(ModelError) as info:
        robot_from_urdf_text(text, file=file)
    message = str(info.value)
    assert file in message
    for needle in needles:
        assert needle in message, (needle, message)
    return info.value


# ------------------------------------------------------------- item 7: deep trees --
def _lengths(n: int) -> list[float]:
    return [0.001 * (1 + i % 7) for i in range(n)]


def _revolute_chain(n: int) -> str:
    lengths = _lengths(n)
    parts = [link("l0")]
    for i in range(1, n + 1):
        parts.append(link(f"l{i}"))
        parts.append(joint(f"j{i}", f"l{i - 1}", f"l{i}", "continuous", "",
                           f'<origin xyz="{lengths[i - 1]} 0 0"/>'))
    return doc("".join(parts))


def _planar_tip(lengths: list[float], q: np.ndarray) -> np.ndarray:
    """Tip of a planar chain: joint i sits L_i along x of body i-1, all axes z."""
    phi = np.concatenate([[0.0], np.cumsum(q)[:-1]])
    return np.array([np.sum(lengths * np.cos(phi)), np.sum(lengths * np.sin(phi)), 0.0])


@pytest.mark.timeout(120)
def test_ten_thousand_link_revolute_chain():
    robot = robot_from_urdf_text(_revolute_chain(CHAIN_LINKS), file=FILE)
    assert robot.nq == CHAIN_LINKS
    assert len(robot.frames) == CHAIN_LINKS + 1
    assert robot.support(CHAIN_LINKS) == tuple(range(CHAIN_LINKS))
    assert robot.support(1) == (0,)
    lengths = np.array(_lengths(CHAIN_LINKS))
    tip = f"l{CHAIN_LINKS}"
    np.testing.assert_allclose(link_pose(robot, np.zeros(robot.nq), tip)[:3, 3],
                               [lengths.sum(), 0.0, 0.0], rtol=0, atol=CHAIN_ATOL)
    q = np.full(robot.nq, 1e-4)
    np.testing.assert_allclose(link_pose(robot, q, tip)[:3, 3], _planar_tip(lengths, q),
                               rtol=0, atol=CHAIN_ATOL)


@pytest.mark.timeout(120)
def test_ten_thousand_link_fixed_chain(tmp_path):
    lengths = _lengths(CHAIN_LINKS)
    parts = [link("base"), link("f0"), joint("j", "base", "f0")]
    for i in range(1, CHAIN_LINKS + 1):
        parts.append(link(f"f{i}"))
        parts.append(joint(f"fx{i}", f"f{i - 1}", f"f{i}", "fixed", "",
                           f'<origin xyz="{lengths[i - 1]} 0 0"/>'))
    path = tmp_path / "fixed_chain.urdf"
    path.write_text(doc("".join(parts)))
    robot = load_urdf(path)
    assert robot.nq == 1 and len(robot.bodies) == 2
    assert len(robot.frames) == CHAIN_LINKS + 2
    assert robot.link_names[:3] == ("base", "f0", "f1")
    assert robot.bodies[1].mass == pytest.approx(CHAIN_LINKS + 1, rel=1e-12)
    q = np.array([0.3])
    tip = link_pose(robot, q, f"f{CHAIN_LINKS}")[:3, 3]
    total = math.fsum(lengths)
    np.testing.assert_allclose(tip, [total * math.cos(0.3), total * math.sin(0.3), 0.0],
                               rtol=0, atol=CHAIN_ATOL)


def test_walk_order_is_depth_first_in_file_order():
    """Branches: bodies, joints and frames come in depth-first, file order."""
    text = doc(link("b") + link("a1") + link("a2") + link("t1") + link("c1") + link("c2")
               + joint("ja1", "b", "a1") + joint("jc1", "b", "c1")
               + joint("ft1", "a1", "t1", "fixed", "") + joint("ja2", "a1", "a2")
               + joint("jc2", "c1", "c2"))
    robot = robot_from_urdf_text(text, file=FILE)
    assert robot.joint_names == ("ja1", "ja2", "jc1", "jc2")
    assert [b.name for b in robot.bodies] == ["b", "a1", "a2", "c1", "c2"]
    assert robot.link_names == ("b", "a1", "t1", "a2", "c1", "c2")
    assert [robot.support(i) for i in range(5)] == [(), (0,), (0, 1), (2,), (2, 3)]


@pytest.mark.timeout(120)
def test_supports_of_a_long_chain_are_cheap():
    n = CHAIN_LINKS
    bodies = tuple(Body(f"b{i}", 1.0, np.zeros(3), np.eye(3)) for i in range(n + 1))
    joints = tuple(Joint(f"j{i}", "revolute", i, i + 1, np.eye(4), np.array([0.0, 0.0, 1.0]))
                   for i in range(n))
    tracemalloc.start()
    try:
        robot = Robot("chain", bodies, joints)
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert peak < SUPPORTS_PEAK_BYTES, peak
    assert robot.support(n) == tuple(range(n))
    assert robot.support(0) == ()


# --------------------------------------------------------- item 18: strict numbers --
BAD_NUMBERS = {
    "underscore": "1_000",
    "infinity": "infinity",
    "lower_nan": "nan",
    "arabic_indic": "\u0661\u0662",
    "fullwidth": "\uff11",
    "hex": "0x10",
    "bare_exponent": "1e",
    "dot": ".",
    "sign": "+",
    "suffix": "1.0f",
    "comma": "1,5",
    "INF": "INF",
}


@pytest.mark.parametrize("case", sorted(BAD_NUMBERS))
def test_non_xsd_numbers_are_refused(case):
    value = BAD_NUMBERS[case]
    inertial = ('<inertial><mass value="' + value + '"/>'
                '<inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial>')
    text = doc(link("base") + link("arm", inertial) + joint("j1", "base", "arm"))
    err = refused(text, "<link name='arm'>/inertial/mass", "value=", repr(value))
    assert err.value == value and err.file == FILE
    assert err.element == "<link name='arm'>/inertial/mass"


@pytest.mark.parametrize("sep", ["\u00a0", "\u2003", ","])
def test_list_separators_are_xml_whitespace_only(sep):
    text = two_links(extra_joints="", extra_links="").replace(
        '<axis xyz="0 0 1"/>', f'<axis xyz="0{sep}0 1"/>')
    refused(text, "<joint name='j1'>/axis", "xyz=")


@pytest.mark.parametrize("value", ["1", "+1.5", "-.5", "5.", "1E3", "-1e-3", " 2.5 ", "007"])
def test_xsd_numbers_are_read(value):
    text = two_links().replace('<axis xyz="0 0 1"/>',
                               f'<origin xyz="{value} 0 0"/><axis xyz="0 0 1"/>')
    robot = robot_from_urdf_text(text, file=FILE)
    assert robot.joints[0].placement[0, 3] == float(value)


def test_tab_and_newline_separate_list_items():
    text = two_links().replace('<axis xyz="0 0 1"/>', '<axis xyz="0\t0\n 1"/>')
    robot = robot_from_urdf_text(text, file=FILE)
    np.testing.assert_array_equal(robot.joints[0].axis, [0.0, 0.0, 1.0])


XACRO_NS = ' xmlns:xacro="http://www.ros.org/wiki/xacro"'
XACRO_CASES = {
    "element": doc('<xacro:property name="l" value="1"/>' + link("base") + link("arm")
                   + joint("j1", "base", "arm"), attrs=XACRO_NS),
    "macro_call": doc(link("base") + link("arm") + '<xacro:arm prefix="a"/>'
                      + joint("j1", "base", "arm"), attrs=XACRO_NS),
    "unbound_prefix": doc('<xacro:property name="l" value="1"/>' + link("base") + link("arm")
                          + joint("j1", "base", "arm")),
    "substitution": two_links(extra_joint='<limit lower="-1" upper="${pi}" effort="1" '
                                          'velocity="1"/>'),
    "find": doc(link("base") + '<link name="arm"><visual><geometry><mesh '
                'filename="$(find arm)/a.stl"/></geometry></visual></link>'
                + joint("j1", "base", "arm")),
}


@pytest.mark.parametrize("case", sorted(XACRO_CASES))
def test_xacro_left_overs_say_run_xacro(case):
    refused(XACRO_CASES[case], "run xacro first")


def test_expanded_xacro_output_with_namespace_declaration_loads():
    """xacro keeps xmlns:xacro on <robot> in its output; the declaration alone is fine."""
    robot = robot_from_urdf_text(doc(link("base") + link("arm") + joint("j1", "base", "arm"),
                                     attrs=XACRO_NS), file=FILE)
    assert robot.nq == 1


def test_xacro_file_name_gives_the_advice(tmp_path):
    bad = tmp_path / "arm.urdf.xacro"
    bad.write_text(two_links().replace('effort="1"', 'effort="e"'))
    with pytest.raises(ModelError, match="run xacro first") as info:
        load_urdf(bad)
    assert str(bad) in str(info.value) and "effort='e'" in str(info.value)
    good = tmp_path / "plain.xacro"
    good.write_text(two_links())
    assert load_urdf(good).nq == 1


MIMIC_CASES = {
    "self": (joint("j2", "arm", "c", extra=LIMIT + '<mimic joint="j2"/>')
             + joint("j3", "c", "d"), ["'j2'", "itself"]),
    "mutual": (joint("j2", "arm", "c", extra=LIMIT + '<mimic joint="j3"/>')
               + joint("j3", "c", "d", extra=LIMIT + '<mimic joint="j2"/>'),
               ["'j2'", "'j3'", "cycle"]),
    "three_cycle": (joint("j2", "arm", "c", extra=LIMIT + '<mimic joint="j3"/>')
                    + joint("j3", "c", "d", extra=LIMIT + '<mimic joint="j1"/>'),
                    ["'j2'", "'j3'", "'j1'", "cycle"]),
    "fixed_target": (joint("j2", "arm", "c", extra=LIMIT + '<mimic joint="jf"/>')
                     + joint("jf", "c", "d", "fixed", ""), ["'j2'", "'jf'", "fixed"]),
}


@pytest.mark.parametrize("case", sorted(MIMIC_CASES))
def test_broken_mimics_are_refused(case):
    joints, needles = MIMIC_CASES[case]
    text = two_links(LIMIT + ('<mimic joint="j2"/>' if case == "three_cycle" else ""),
                     link("c") + link("d"), joints)
    refused(text, *needles)


def test_mimic_chain_without_cycle_loads():
    text = two_links(extra_links=link("c"),
                     extra_joints=joint("j2", "arm", "c", extra=LIMIT + '<mimic joint="j1"/>'))
    assert robot_from_urdf_text(text, file=FILE).nq == 2


def test_mimic_on_a_fixed_joint_is_ignored():
    """Some URDFs (Talos grippers) put <mimic> on fixed joints, where it does nothing."""
    text = two_links(extra_links=link("c"),
                     extra_joints=joint("jf", "arm", "c", "fixed", '<mimic joint="j1"/>'))
    assert robot_from_urdf_text(text, file=FILE).nq == 1


def _findings(text: str, kind: str) -> list:
    robot = robot_from_urdf_text(text, file=FILE)
    return [f for f in robot.findings if f.kind == kind]


def test_reversed_continuous_limits_are_a_finding():
    text = doc(link("base") + link("arm") + joint(
        "j1", "base", "arm", "continuous", '<limit lower="1" upper="-1" effort="1" velocity="1"/>'))
    (f,) = _findings(text, "ignored_continuous_limits")
    assert "'j1'" in f.detail and "lower=1.0" in f.detail and "upper=-1.0" in f.detail


@pytest.mark.parametrize("attr", ["damping", "friction"])
def test_negative_damping_and_friction_are_refused(attr):
    text = two_links(LIMIT + f'<dynamics {attr}="-0.5"/>')
    err = refused(text, "<joint name='j1'>/dynamics", f"{attr}=", "-0.5", "negative")
    assert err.value == "-0.5"


@pytest.mark.parametrize("attr", ["effort", "velocity"])
def test_negative_effort_and_velocity_are_findings(attr):
    text = two_links(LIMIT.replace(f'{attr}="1"', f'{attr}="-2"'))
    (f,) = _findings(text, "negative_limit")
    assert "'j1'" in f.detail and attr in f.detail and "-2" in f.detail


@pytest.mark.parametrize("attr", ["effort", "velocity"])
def test_limit_without_effort_or_velocity_is_a_finding(attr):
    text = two_links(LIMIT.replace(f'{attr}="1"', ""))
    (f,) = _findings(text, "incomplete_limit")
    assert "'j1'" in f.detail and repr(attr) in f.detail
    assert f.body == "arm"


# ----------------------------------------------------------- item 20: encodings --
def test_declared_iso_8859_1_is_read(tmp_path):
    text = doc(link("base") + link("bras_\u00e9") + joint("j1", "base", "bras_\u00e9"),
               head='<?xml version="1.0" encoding="ISO-8859-1"?>')
    path = tmp_path / "latin1.urdf"
    path.write_bytes(text.encode("iso-8859-1"))
    robot = load_urdf(path)
    assert robot.link_names == ("base", "bras_\u00e9")


def test_undeclared_non_utf8_byte_is_refused_with_its_offset(tmp_path):
    text = doc(link("base") + link("bras_\u00e9") + joint("j1", "base", "bras_\u00e9"))
    data = text.encode("iso-8859-1")
    path = tmp_path / "latin1.urdf"
    path.write_bytes(data)
    with pytest.raises(ModelError, match="not UTF-8") as info:
        load_urdf(path)
    offset = data.index("\u00e9".encode("iso-8859-1"))
    assert f"byte {offset}" in str(info.value)
    assert "encoding" in str(info.value)


def test_text_may_be_bytes():
    """robot_from_urdf_text accepts an XML document as bytes (its declaration honoured)."""
    text = doc(link("base") + link("\u00e9") + joint("j1", "base", "\u00e9"),
               head='<?xml version="1.0" encoding="ISO-8859-1"?>')
    robot = robot_from_urdf_text(text.encode("iso-8859-1"), file=FILE)
    assert robot.link_names == ("base", "\u00e9")
    assert robot_from_urdf_text(two_links().encode(), file=FILE).nq == 1


def test_other_declared_encodings_are_honoured_and_unknown_ones_named():
    text = doc(link("base") + link("\u65e5") + joint("j1", "base", "\u65e5"),
               head='<?xml version="1.0" encoding="Shift_JIS"?>')
    robot = robot_from_urdf_text(text.encode("shift_jis"), file=FILE)
    assert robot.link_names == ("base", "\u65e5")
    utf16 = robot_from_urdf_text(text.replace("Shift_JIS", "UTF-16").encode("utf-16"), file=FILE)
    assert utf16.link_names == ("base", "\u65e5")
    bogus = text.replace("Shift_JIS", "no-such-code")
    err = refused(bogus.encode("utf-8"), "'no-such-code'", "unknown encoding")
    assert err.value == "no-such-code"


# ----------------------------------------------------- items 15/16: bad arguments --
@pytest.mark.parametrize("path", [None, b"<robot/>", 3.5])
def test_load_urdf_refuses_a_non_path(path):
    with pytest.raises(ModelError, match="path") as info:
        load_urdf(path)
    assert info.value.value is path or info.value.value == path


@pytest.mark.parametrize("text", [None, 12])
def test_robot_from_urdf_text_refuses_non_text(text):
    with pytest.raises(ModelError, match="text"):
        robot_from_urdf_text(text, file=FILE)


@pytest.mark.parametrize("gravity", [[0, 0], [math.nan, 0, 0], [0, 0, math.inf], "down", None])
def test_bad_gravity_is_refused(gravity):
    with pytest.raises(ModelError, match="gravity"):
        robot_from_urdf_text(two_links(), file=FILE, gravity=gravity)
    with pytest.raises(ModelError, match="gravity"):
        from_dh([DHRow(a=1.0, mass=1.0)], gravity=gravity)


@pytest.mark.parametrize("armature", [[0.1], (0.1,), 0.1, "j1"])
def test_armature_must_be_a_mapping(armature):
    with pytest.raises(ModelError, match="mapping"):
        robot_from_urdf_text(two_links(), file=FILE, armature=armature)


@pytest.mark.parametrize("value", ["a", None, math.nan, -1.0])
def test_armature_values_must_be_numbers(value):
    with pytest.raises(ModelError, match="'j1'") as info:
        robot_from_urdf_text(two_links(), file=FILE, armature={"j1": value})
    assert info.value.element == "armature"


@pytest.mark.parametrize("rows", [[[1, 2]], [(0.0, 0.0, 1.0, 0.0)], [None]])
def test_from_dh_names_the_bad_row(rows):
    with pytest.raises(ModelError, match="DH row 1") as info:
        from_dh(rows)
    assert "DHRow" in str(info.value)


@pytest.mark.parametrize("field", ["theta", "mass"])
def test_from_dh_refuses_non_numeric_fields(field):
    with pytest.raises(ModelError, match="DH row 1"):
        from_dh([DHRow(**{field: "x"})])


def test_from_dh_accepts_a_numpy_table_of_rows():
    rows = np.array([DHRow(a=1.0, mass=1.0)], dtype=object)
    assert from_dh(rows).nq == 1


@pytest.mark.parametrize("big", [1e308, 1.7e308])
def test_inertia_findings_survive_huge_tensors(big):
    tensor = np.diag([big, big, 1.0])
    kinds = {f.kind for f in inertia_findings("l", 1.0, tensor)}  # no LinAlgError
    # The check is relative (INERTIA_CHECK_RTOL): a moment of 1 next to 1e308 is zero.
    assert kinds == {"inertia_not_positive_definite"}
    assert inertia_findings("l", 1.0, np.diag([big, big, big])) == []


def test_huge_inertias_are_refused_naming_the_link():
    inertial = ('<inertial><mass value="1"/><inertia ixx="1e308" iyy="1e308" izz="1e308" '
                'ixy="0" ixz="0" iyz="0"/></inertial>')
    err = refused(doc(link("base") + link("arm", inertial) + joint("j1", "base", "arm")),
                  "<link name='arm'>/inertial/inertia", "ixx='1e308'", "too large")
    assert err.value == "1e308"


def test_merging_that_overflows_is_refused_naming_the_body():
    """Masses and offsets below the bound whose parallel-axis term m d² overflows."""
    heavy = '<inertial><mass value="1e150"/></inertial>'
    text = doc(link("base") + link("arm", heavy) + link("tip", heavy) + joint("j1", "base", "arm")
               + joint("f", "arm", "tip", "fixed", "", '<origin xyz="1e200 0 0"/>'))
    refused(text, "'arm'", "overflows")


def test_inertia_findings_scale_invariant():
    """A change of mass unit (mass and tensor scaled together) does not change the
    findings: the check is relative, down to 1e-300 and up to 1e307. With the mass
    kept, a tensor below m·(1 µm)² is a point mass (its moments are equal, zero), not a
    broken triangle."""
    bad = np.diag([0.1, 0.1, 0.5])
    small = {f.kind for f in inertia_findings("l", 1.0, bad)}
    huge = {f.kind for f in inertia_findings("l", 1e307, bad * 1e307)}
    tiny = {f.kind for f in inertia_findings("l", 1e-300, bad * 1e-300)}
    assert small == huge == tiny == {"inertia_triangle_inequality"}
    point = {f.kind for f in inertia_findings("l", 1.0, bad * 1e-13)}
    assert point == set()


def test_robot_shape_errors_are_model_errors():
    base = Body("b0", 1.0, np.zeros(3), np.eye(3))
    with pytest.raises(ModelError, match="com"):
        Body("b", 1.0, np.zeros(2), np.eye(3))
    with pytest.raises(ModelError, match="placement"):
        Joint("j", "revolute", 0, 1, np.eye(3), np.array([0.0, 0.0, 1.0]))
    arm = Body("b1", 1.0, np.zeros(3), np.eye(3))
    j = Joint("j", "revolute", 0, 1, np.eye(4), np.array([0.0, 0.0, 1.0]))
    with pytest.raises(ModelError, match="armature"):
        Robot("r", (base, arm), (j,), armature=np.zeros(3))
    with pytest.raises(ModelError, match="joints"):
        Robot("r", (base, arm), ())
    with pytest.raises(ModelError, match="topological"):
        Robot("r", (base, arm), (Joint("j", "revolute", 1, 1, np.eye(4), np.ones(3)),))


# ----------------------------------------------------------------- item 6 --------
def test_repr_is_one_short_line():
    robot = robot_from_urdf_text(two_links(), file=FILE, floating_base=True)
    text = repr(robot)
    assert "\n" not in text and len(text) <= MAX_REPR_CHARS
    for needle in ("'r'", "nq=8", "nv=7", "bodies=2", "floating_base=True", FILE):
        assert needle in text, (needle, text)


def test_model_error_carries_value_and_survives_pickling():
    err = refused(two_links().replace('effort="1"', 'effort="much"'), "effort='much'")
    assert (err.file, err.element, err.value) == (FILE, "<joint name='j1'>/limit", "much")
    assert "not numeric" in err.reason
    copy = pickle.loads(pickle.dumps(err))
    assert (copy.file, copy.element, copy.value, copy.reason, str(copy)) == (
        err.file, err.element, err.value, err.reason, str(err))


def test_massless_links_of_a_fixed_root_are_not_findings():
    text = doc('<link name="world"/><link name="mount"/>' + link("arm") + '<link name="tool"/>'
               + joint("w", "world", "mount", "fixed", "") + joint("j1", "mount", "arm")
               + joint("t", "arm", "tool", "fixed", ""))
    fixed = robot_from_urdf_text(text, file=FILE)
    assert {f.body for f in fixed.findings if f.kind == "massless_link"} == {"tool"}
    text_floating = text.replace('<link name="world"/>', "").replace(
        joint("w", "world", "mount", "fixed", ""), "")
    floating = robot_from_urdf_text(text_floating, True, file=FILE)
    assert {f.body for f in floating.findings if f.kind == "massless_link"} == {"mount", "tool"}
