"""The SRDF's rotor parameters (mtr_dyn.io.srdf) on small files written to tmp_path.

* ``srdf_armature``: armature = rotor inertia (attribute ``mass``) × gear ratio², per
  joint asked for, in the order asked; joints without an entry get 0; entries for joints
  not asked for are skipped (even when they are incomplete in their numbers);
* a missing attribute is a ModelError naming the file and the element; a number that is
  not one, negative or not finite names the joint;
* a missing file, bad XML and entities are refused with a ModelError naming the SRDF;
* ``has_rotor_params``: whether the section is there.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from mtr_dyn.errors import ModelError
from mtr_dyn.io.srdf import has_rotor_params, srdf_armature


def _srdf(tmp_path: Path, body: str, name: str = "robot.srdf") -> Path:
    path = tmp_path / name
    path.write_text(f'<?xml version="1.0"?>\n<robot name="r">{body}</robot>\n')
    return path


ROTORS = """<rotor_params>
  <joint name="j1" mass="2e-4" gear_ratio="100"/>
  <joint name="j2" mass="3.5e-5" gear_ratio="60.5"/>
  <joint name="other" mass="1" gear_ratio="2"/>
</rotor_params>"""


def test_armature_is_rotor_inertia_times_gear_ratio_squared(tmp_path: Path) -> None:
    path = _srdf(tmp_path, ROTORS)
    arm = srdf_armature(path, ["j2", "j1", "j3"])
    assert list(arm) == ["j2", "j1", "j3"]  # the order asked for
    assert arm["j1"] == pytest.approx(2e-4 * 100**2, rel=1e-15)  # 2.0 kg m²
    assert arm["j2"] == pytest.approx(3.5e-5 * 60.5**2, rel=1e-15)
    assert arm["j3"] == 0.0  # no entry
    assert "other" not in arm  # an entry not asked for is skipped
    assert srdf_armature(str(path), ()) == {}
    assert has_rotor_params(path)


def test_no_rotor_section(tmp_path: Path) -> None:
    path = _srdf(tmp_path, '<group name="arm"><joint name="j1"/></group>')
    assert not has_rotor_params(path)
    assert srdf_armature(path, ["j1"]) == {"j1": 0.0}


@pytest.mark.parametrize("attrs", ['mass="1" gear_ratio="2"', 'name="j1" gear_ratio="2"',
                                   'name="j1" mass="1"'])  # fmt: skip
def test_missing_attribute_names_file_and_element(tmp_path: Path, attrs: str) -> None:
    path = _srdf(tmp_path, f"<rotor_params><joint {attrs}/></rotor_params>")
    with pytest.raises(ModelError, match="name, mass, gear_ratio") as info:
        srdf_armature(path, ["j1"])
    assert info.value.file == str(path)
    assert info.value.element == "<rotor_params><joint>"
    assert str(path) in str(info.value)


def test_missing_attribute_is_refused_even_for_a_joint_not_asked_for(tmp_path: Path) -> None:
    path = _srdf(tmp_path, '<rotor_params><joint name="x" mass="1"/></rotor_params>')
    with pytest.raises(ModelError):
        srdf_armature(path, ["j1"])


@pytest.mark.parametrize("mass", ["abc", "-1", "nan", "inf"])
def test_bad_numbers_name_the_joint(tmp_path: Path, mass: str) -> None:
    path = _srdf(tmp_path, f'<rotor_params><joint name="j1" mass="{mass}" gear_ratio="2"/>'
                           "</rotor_params>")  # fmt: skip
    with pytest.raises(ModelError, match="j1") as info:
        srdf_armature(path, ["j1"])
    assert str(path) in str(info.value)
    # Not asked for: its numbers are never read.
    assert srdf_armature(path, ["j2"]) == {"j2": 0.0}


def test_bad_xml_and_missing_file_name_the_srdf(tmp_path: Path) -> None:
    bad = tmp_path / "bad.srdf"
    bad.write_text("<robot><rotor_params></robot>")
    for fn in (has_rotor_params, lambda p: srdf_armature(p, ["j1"])):
        with pytest.raises(ModelError, match="not well-formed") as info:
            fn(bad)
        assert info.value.file == str(bad)
    missing = tmp_path / "none.srdf"
    with pytest.raises(ModelError, match="cannot read the SRDF") as info:
        has_rotor_params(missing)
    assert info.value.file == str(missing)


@pytest.mark.parametrize(
    "doctype",
    [
        '<!DOCTYPE robot [<!ENTITY r "100">]>',
        '<!DOCTYPE robot [<!ENTITY r SYSTEM "file:///etc/hostname">]>',
    ],
    ids=["internal", "external"],
)
def test_entities_are_refused_naming_the_srdf(tmp_path: Path, doctype: str) -> None:
    path = tmp_path / "entity.srdf"
    path.write_text(
        f'<?xml version="1.0"?>\n{doctype}\n<robot name="r"><rotor_params>'
        '<joint name="j1" mass="1" gear_ratio="&r;"/></rotor_params></robot>'
    )
    with pytest.raises(ModelError, match="unsafe XML") as info:
        srdf_armature(path, ["j1"])
    assert info.value.file == str(path)
    with pytest.raises(ModelError, match="unsafe XML"):
        has_rotor_params(path)
