"""The minimiser keeps the body a defect needs and drops the others."""

from __future__ import annotations

import xml.etree.ElementTree as ET

import pytest

from mtr_dyn.validation.defects.minimise import body_count, minimise, without

MJCF = """<mujoco model="m">
  <option gravity="0 0 -9.81"/>
  <worldbody>
    <body name="base">
      <joint name="j0" type="hinge"/>
      <geom size=".1" mass="1"/>
      <site name="s"/>
      <body name="a"><joint name="ja"/><geom size=".1" mass="1"/>
        <body name="a2"><joint name="ja2"/><geom size=".1" mass="1"/></body>
      </body>
      <body name="bad"><joint name="jb" damping="3"/><geom size=".1" mass="7" rgba="1 0 0 1"/>
      </body>
    </body>
    <body name="other"><joint name="jo"/><geom size=".1" mass="1"/></body>
  </worldbody>
  <actuator><motor joint="ja"/></actuator>
</mujoco>"""

URDF = """<robot name="r">
  <link name="root"><inertial><mass value="1"/></inertial><visual/></link>
  <link name="mid"><inertial><mass value="1"/></inertial></link>
  <link name="bad"><inertial><mass value="0"/></inertial></link>
  <link name="leaf"><inertial><mass value="1"/></inertial></link>
  <link name="side"><inertial><mass value="1"/></inertial></link>
  <joint name="j1" type="revolute"><parent link="root"/><child link="mid"/></joint>
  <joint name="j2" type="fixed"><parent link="mid"/><child link="bad"/></joint>
  <joint name="j3" type="revolute"><parent link="bad"/><child link="leaf"/></joint>
  <joint name="j4" type="revolute"><parent link="root"/><child link="side"/></joint>
</robot>"""


def _mjcf_has_heavy_body(text: str) -> bool:
    """The stand-in defect: some body carries a geom of mass 7 (only 'bad' does)."""
    root = ET.fromstring(text)
    return any(g.get("mass") == "7" for b in root.iter("body") for g in b.findall("geom"))


def _urdf_has_massless_link(text: str) -> bool:
    root = ET.fromstring(text)
    return any(m.get("value") == "0" for m in root.iter("mass"))


def _names(text: str, tag: str) -> list[str]:
    return [e.get("name", "") for e in ET.fromstring(text).iter(tag)]


def test_mjcf_keeps_the_body_the_defect_needs_and_drops_the_others() -> None:
    out = minimise(MJCF, "mjcf", _mjcf_has_heavy_body)
    # 'bad' hangs from 'base': the base stays as its parent; everything else goes.
    assert _names(out.text, "body") == ["base", "bad"]
    assert (out.bodies_before, out.bodies_after) == (5, 2)
    assert _mjcf_has_heavy_body(out.text)
    assert "actuator" not in out.text and "site" not in out.text
    assert "rgba" not in out.text and "damping" not in out.text  # attributes go too
    # The joints go as well: the stand-in defect needs none.
    assert _names(out.text, "joint") == []


def test_an_attribute_the_defect_needs_stays() -> None:
    def needs_rgba(text: str) -> bool:
        return _mjcf_has_heavy_body(text) and 'rgba="1 0 0 1"' in text

    out = minimise(MJCF, "mjcf", needs_rgba)
    assert 'rgba="1 0 0 1"' in out.text and "damping" not in out.text


def test_urdf_drops_subtrees_and_the_root_above_the_needed_link() -> None:
    out = minimise(URDF, "urdf", _urdf_has_massless_link)
    assert _names(out.text, "link") == ["bad"]
    assert _names(out.text, "joint") == []
    assert body_count(ET.fromstring(out.text), "urdf") == 1


def test_a_kept_name_is_never_removed() -> None:
    out = minimise(URDF, "urdf", _urdf_has_massless_link, keep=["leaf"])
    assert "leaf" in _names(out.text, "link") and "bad" in _names(out.text, "link")
    assert "side" not in _names(out.text, "link")


def test_a_defect_absent_from_the_model_is_refused() -> None:
    with pytest.raises(ValueError, match="does not show"):
        minimise(URDF, "urdf", lambda text: False)


def test_without_removes_the_visuals() -> None:
    assert "visual" not in without(URDF, ("visual",))
