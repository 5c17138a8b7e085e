"""``mtr_dyn.io.mjcf.defaults``: ``<include>`` replaced by the included file's elements
(inside the model's folder only, with the file remembered for errors), and
``<default>`` classes: nested classes inherit, an element's own attributes win, and
``resolve`` says which default gave each attribute."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

from mtr_dyn.errors import ModelError
from mtr_dyn.io.mjcf.defaults import (
    DEFAULT_CLASS,
    MAX_INCLUDE_DEPTH,
    Files,
    expand_includes,
    read_defaults,
    resolve,
)

DEFAULTS = """<mujoco>
  <default>
    <joint damping="1" armature="0.1"/>
    <default class="arm">
      <joint damping="2"/>
      <geom density="500"/>
      <default class="finger"><joint armature="0.5"/></default>
    </default>
  </default>
</mujoco>"""


def _classes():  # noqa: ANN202
    root = ET.fromstring(DEFAULTS)
    files = Files("m.xml")
    return read_defaults(root, files), files


def test_nested_classes_inherit_and_override() -> None:
    classes, files = _classes()
    assert set(classes) == {DEFAULT_CLASS, "arm", "finger"}
    joint = ET.Element("joint", {"class": "finger", "name": "j"})
    a = resolve(joint, DEFAULT_CLASS, classes, files, "body/joint")
    assert dict(a.values) == {"damping": "2", "armature": "0.5", "name": "j"}
    assert "finger" in a.origin["armature"] and "arm" in a.origin["damping"]
    assert "name" not in a.origin  # its own attribute


def test_the_enclosing_class_applies_unless_the_element_names_one() -> None:
    classes, files = _classes()
    own = ET.Element("joint", {"damping": "9"})
    a = resolve(own, "arm", classes, files, "w")  # childclass="arm" of a body
    assert dict(a.values) == {"damping": "9", "armature": "0.1"}
    assert "damping" not in a.origin
    plain = resolve(ET.Element("geom"), DEFAULT_CLASS, classes, files, "w")
    assert dict(plain.values) == {}
    with pytest.raises(ModelError, match="names no <default class>"):
        resolve(ET.Element("joint", {"class": "nope"}), DEFAULT_CLASS, classes, files, "w")


def test_duplicate_and_nameless_nested_classes_are_refused() -> None:
    dup = "<mujoco><default><default class='a'/><default class='a'/></default></mujoco>"
    with pytest.raises(ModelError, match="duplicate default class"):
        read_defaults(ET.fromstring(dup), Files("m.xml"))
    nameless = "<mujoco><default><default/></default></mujoco>"
    with pytest.raises(ModelError, match="needs a class"):
        read_defaults(ET.fromstring(nameless), Files("m.xml"))


def _model(tmp_path: Path, main: str) -> tuple[ET.Element, Files]:
    files = Files(str(tmp_path / "main.xml"))
    root = ET.fromstring(main)
    files.mark(root, files.main)
    return root, files


def test_an_include_is_replaced_by_the_files_children_in_place(tmp_path: Path) -> None:
    root, files = _model(
        tmp_path,
        "<mujoco><worldbody><body name='a'/><include file='parts/b.xml'/>"
        "<body name='c'/></worldbody></mujoco>",
    )
    (tmp_path / "parts").mkdir()
    (tmp_path / "parts" / "b.xml").write_text(
        "<mujoco><body name='b1'/><body name='b2'/></mujoco>")
    expand_includes(root, tmp_path, files)
    names = [b.get("name") for b in root.find("worldbody")]
    assert names == ["a", "b1", "b2", "c"]
    b1 = root.find("worldbody")[1]
    assert files.of(b1) == str((tmp_path / "parts" / "b.xml").resolve())
    assert files.of(root) == files.main


@pytest.mark.parametrize("name", ["../outside.xml", "/etc/hostname"])
def test_an_include_outside_the_folder_is_refused(tmp_path: Path, name: str) -> None:
    model = tmp_path / "model"
    model.mkdir()
    (tmp_path / "outside.xml").write_text("<mujoco/>")
    root, files = _model(model, f"<mujoco><include file='{name}'/></mujoco>")
    with pytest.raises(ModelError, match="leaves the model's folder"):
        expand_includes(root, model, files)


def test_a_cycle_of_includes_stops_at_the_depth_limit(tmp_path: Path) -> None:
    (tmp_path / "loop.xml").write_text("<mujoco><include file='loop.xml'/></mujoco>")
    root, files = _model(tmp_path, "<mujoco><include file='loop.xml'/></mujoco>")
    with pytest.raises(ModelError, match=f"deeper than {MAX_INCLUDE_DEPTH}"):
        expand_includes(root, tmp_path, files)


def test_an_included_file_must_be_mujoco_and_named(tmp_path: Path) -> None:
    (tmp_path / "robot.xml").write_text("<robot/>")
    root, files = _model(tmp_path, "<mujoco><include file='robot.xml'/></mujoco>")
    with pytest.raises(ModelError, match="expected <mujoco>"):
        expand_includes(root, tmp_path, files)
    root, files = _model(tmp_path, "<mujoco><include/></mujoco>")
    with pytest.raises(ModelError, match="'file'"):
        expand_includes(root, tmp_path, files)
