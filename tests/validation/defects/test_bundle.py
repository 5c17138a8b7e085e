"""``--bundle``: a folder per defect with the minimised model, a reproducer that exits 1
on it, and a README with the versions and the output."""

from __future__ import annotations

import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

from mtr_dyn.validation.defects.bundle import target_of, write_bundle
from mtr_dyn.validation.defects.catalogue import catalogue
from mtr_dyn.validation.document import versions

INERTIA = '<inertia ixx="1e-6" iyy="1e-6" izz="1e-6" ixy="0" ixz="0" iyz="0"/>'
LINK = '<link name="{n}"><inertial><mass value="{m}"/>' + INERTIA + '</inertial>' \
       '<visual><geometry><mesh filename="package://nowhere/{n}.stl"/></geometry></visual></link>'
JOINT = ('<joint name="{c}_joint" type="{t}"><parent link="{p}"/><child link="{c}"/>'
         '<axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>')


def _robot() -> str:
    """base - leg - foot (mass 0, an inertia), and base - arm - hand: 5 links."""
    links = [LINK.format(n=n, m=0 if n == "foot" else 1)
             for n in ("base", "leg", "foot", "arm", "hand")]
    joints = [JOINT.format(c="leg", p="base", t="revolute"),
              JOINT.format(c="foot", p="leg", t="fixed"),
              JOINT.format(c="arm", p="base", t="revolute"),
              JOINT.format(c="hand", p="arm", t="revolute")]
    return '<robot name="r">' + "".join(links + joints) + "</robot>"


def _doc(path: Path) -> dict:
    row = {"name": "r", "source": "urdf", "urdf_path": str(path), "findings": [
        {"kind": "drake_importer_changed", "body": "foot",
         "detail": "Drake's parser changed mass: URDF 0. -> Drake 1.; inertia: ..."}]}
    found = versions()
    return {"versions": found, "robots": [row], "defects": catalogue([row], found)}


def test_bundle_writes_the_minimised_model_a_failing_reproducer_and_a_readme(
        tmp_path: Path) -> None:
    model = tmp_path / "r.urdf"
    model.write_text(_robot(), encoding="utf-8")
    out = tmp_path / "bundle"
    out.mkdir()
    (did,) = write_bundle(_doc(model), out)
    folder = out / "drake-massless_link_mass"
    assert did["folder"] == str(folder)
    assert (did["bodies_before"], did["bodies_after"]) == (5, 1)
    links = [e.get("name") for e in ET.parse(folder / "model.urdf").getroot().iter("link")]
    assert links == ["foot"]
    assert did["exit"] == 1
    run = subprocess.run([sys.executable, "-I", "reproduce.py"], cwd=folder,
                         capture_output=True, text=True, check=False, timeout=120)
    assert run.returncode == 1, run.stdout + run.stderr
    readme = (folder / "README.md").read_text(encoding="utf-8")
    assert f"drake {versions()['drake']}" in readme
    assert "DEFECT PRESENT" in readme and "expected:" in readme
    assert "(1 body)" in readme


def test_a_defect_without_a_template_is_skipped_with_its_reason(tmp_path: Path) -> None:
    doc = {"versions": {}, "robots": [], "defects": [
        {"id": "x-y", "engine": "x", "kind": "y", "reproducer": None, "format": None}]}
    (did,) = write_bundle(doc, tmp_path)
    assert did == {"id": "x-y", "skipped": "no reproducer template for this kind"}
    assert list(tmp_path.iterdir()) == []


def test_the_joint_is_read_from_the_cause_text_even_with_quotes() -> None:
    defect = {"reproducer": "joint_position", "bodies": {"h": ["b"]}, "examples": {
        "h": "joint placement of joint \"it's\" of body 'b': MuJoCo anchor [0 0 0] m"}}
    assert target_of(defect, "h") == "it's"
    defect["examples"]["h"] = "joint placement of joint 'abdomen_z' of body 'lwaist': ..."
    assert target_of(defect, "h") == "abdomen_z"


def test_an_included_file_is_inlined_so_the_model_travels_alone(tmp_path: Path) -> None:
    from mtr_dyn.validation.defects.bundle import model_text

    (tmp_path / "parts.xml").write_text(
        '<mujoco><worldbody><body name="inside"><geom size=".1"/></body></worldbody>'
        '</mujoco>', encoding="utf-8")
    main = tmp_path / "main.xml"
    main.write_text('<mujoco model="m"><include file="parts.xml"/><option gravity="0 0 -1"/>'
                    '</mujoco>', encoding="utf-8")
    text = model_text(main, "mjcf")
    assert text is not None and "<include" not in text
    assert [b.get("name") for b in ET.fromstring(text).iter("body")] == ["inside"]
    dtd = tmp_path / "dtd.xml"
    dtd.write_text('<!DOCTYPE mujoco [<!ATTLIST geom size CDATA "1">]><mujoco/>',
                   encoding="utf-8")
    assert model_text(dtd, "mjcf") is None
