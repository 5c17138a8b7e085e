"""``mtr_dyn.io.urdf_elements.ElementReader``: one URDF element at a time. Numbers in
XML Schema's form only, inertias brought from the ``<inertial>`` axes to the link's,
limits with their findings, and xacro left in the text refused with the fix.

(Whole files, and hostile ones: tests/io/test_urdf.py, test_urdf_adversarial.py.)
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from mtr_dyn.errors import ModelError
from mtr_dyn.io.urdf_elements import MAX_INERTIAL, XACRO_ADVICE, ElementReader

R = ElementReader("arm.urdf")


def el(text: str) -> ET.Element:
    return ET.fromstring(text)


@pytest.mark.parametrize(("text", "values"), [
    ("1 2 3", [1.0, 2.0, 3.0]),
    ("\t-1.5e-3\n +.5  7. ", [-1.5e-3, 0.5, 7.0]),
])
def test_xml_schema_numbers_separated_by_xml_whitespace(text: str, values: list) -> None:
    np.testing.assert_array_equal(R.floats(el(f'<o xyz="{text}"/>'), "xyz", 3, None, "o"), values)


@pytest.mark.parametrize(("text", "why"), [
    ("1 2", "expected 3 numbers"),
    ("1 2 nan", "not finite"),
    ("1 2 1e999", "not finite"),
    ("1 2 0x10", "not an XML Schema number"),
    ("1 2 1,5", "expected 3 numbers|not an XML Schema number"),
    ("1 2 ١", "not an XML Schema number"),  # an Arabic-Indic digit: float() takes it
])
def test_what_is_not_three_finite_schema_numbers_is_refused(text: str, why: str) -> None:
    with pytest.raises(ModelError, match=why) as info:
        R.floats(el(f'<o xyz="{text}"/>'), "xyz", 3, None, "<joint name='j'>/origin")
    assert "arm.urdf" in str(info.value)


def test_defaults_and_missing_required_attributes() -> None:
    np.testing.assert_array_equal(R.floats(el("<o/>"), "xyz", 3, [0, 0, 0], "o"), [0, 0, 0])
    with pytest.raises(ModelError, match="missing required attribute 'value'"):
        R.scalar(el("<mass/>"), "value", None, "m")
    with pytest.raises(ModelError, match="negative"):
        R.nonnegative(el('<d damping="-1"/>'), "damping", "d")


def test_an_inertial_turned_by_rpy_is_rotated_into_link_axes() -> None:
    link = R.link(el(
        '<link name="l"><inertial><origin xyz="0.1 0 0" rpy="0.3 -0.2 0.5"/>'
        '<mass value="2"/><inertia ixx="1" iyy="2" izz="2.5" ixy="0" ixz="0" iyz="0"/>'
        "</inertial></link>"
    ))
    rot = Rotation.from_euler("xyz", [0.3, -0.2, 0.5]).as_matrix()  # URDF rpy: fixed axes
    np.testing.assert_allclose(link.inertia, rot @ np.diag([1.0, 2.0, 2.5]) @ rot.T, atol=1e-14)
    np.testing.assert_array_equal(link.com, [0.1, 0.0, 0.0])
    assert link.mass == 2.0 and link.has_inertial


def test_a_link_without_inertial_is_massless_and_bad_masses_are_refused() -> None:
    bare = R.link(el('<link name="l"/>'))
    assert bare.mass == 0.0 and not bare.has_inertial
    with pytest.raises(ModelError, match="without <mass>"):
        R.link(el('<link name="l"><inertial/></link>'))
    with pytest.raises(ModelError, match="negative"):
        R.link(el('<link name="l"><inertial><mass value="-1"/></inertial></link>'))
    with pytest.raises(ModelError, match="too large"):
        R.link(el(f'<link name="l"><inertial><mass value="{MAX_INERTIAL * 10:g}"/>'
                  "</inertial></link>"))
    with pytest.raises(ModelError, match="'name'"):
        R.link(el('<link name=" "/>'))


def _joint(kind: str, inner: str = "") -> ET.Element:
    return el(f'<joint name="j" type="{kind}"><parent link="a"/><child link="b"/>{inner}</joint>')


def test_a_joint_axis_is_normalised_and_defaults_to_x() -> None:
    j = R.joint(_joint("revolute", '<axis xyz="0 3 4"/><limit lower="-1" upper="2" '
                                   'effort="5" velocity="3"/>'))
    np.testing.assert_allclose(j.axis, [0.0, 0.6, 0.8])
    assert (j.lower, j.upper, j.effort, j.velocity) == (-1.0, 2.0, 5.0, 3.0)
    assert not j.findings
    np.testing.assert_array_equal(R.joint(_joint("continuous")).axis, [1.0, 0.0, 0.0])
    with pytest.raises(ModelError, match="zero length"):
        R.joint(_joint("prismatic", '<axis xyz="0 0 0"/>'))


def test_limits_findings_and_errors() -> None:
    j = R.joint(_joint("revolute", '<limit lower="0" upper="1" velocity="-2"/>'))
    kinds = sorted(f.kind for f in j.findings)
    assert kinds == ["incomplete_limit", "negative_limit"]
    assert j.effort == math.inf
    with pytest.raises(ModelError, match="lower=2.0 > upper=1.0"):
        R.joint(_joint("prismatic", '<limit lower="2" upper="1" effort="1" velocity="1"/>'))
    c = R.joint(_joint("continuous", '<limit lower="2" upper="1" effort="1" velocity="1"/>'))
    assert (c.lower, c.upper) == (-math.inf, math.inf)
    assert [f.kind for f in c.findings] == ["ignored_continuous_limits"]


def test_unsupported_or_incomplete_joints_are_refused() -> None:
    with pytest.raises(ModelError, match="'planar' is not supported"):
        R.joint(_joint("planar"))
    with pytest.raises(ModelError, match="missing required attribute 'type'"):
        R.joint(el('<joint name="j"><parent link="a"/><child link="b"/></joint>'))
    with pytest.raises(ModelError, match="missing <child"):
        R.joint(el('<joint name="j" type="fixed"><parent link="a"/></joint>'))


def test_xacro_left_in_the_text_is_refused_with_the_fix() -> None:
    ns = 'xmlns:xacro="http://www.ros.org/wiki/xacro"'
    R.refuse_xacro(el(f'<robot {ns} name="r"><link name="a"/></robot>'))  # declaration only
    for body in ('<xacro:macro name="m"/>', '<link name="${prefix}a"/>',
                 '<link name="a"><inertial><mass value="$(arg m)"/></inertial></link>'):
        with pytest.raises(ModelError) as info:
            R.refuse_xacro(el(f'<robot {ns} name="r">{body}</robot>'))
        assert XACRO_ADVICE in str(info.value)
