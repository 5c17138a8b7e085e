"""Every reproducer kind, generated on a small model, runs in a child process: exit 1
with the defect present, 0 on a model without it; none imports mtr_dyn."""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import pytest

from mtr_dyn.io.registry import robot_record
from mtr_dyn.validation.defects.reproducer import TEMPLATES, reproducer_script
from mtr_dyn.validation.document import versions

INERTIA = '<inertia ixx="1e-6" iyy="1e-6" izz="1e-6" ixy="0" ixz="0" iyz="0"/>'
URDF = """<robot name="r">
  <link name="base"><inertial><mass value="1"/>{i}</inertial></link>
  <link name="foot"><inertial><mass value="{m}"/>{i}</inertial></link>
  <joint name="f" type="fixed"><parent link="base"/><child link="foot"/></joint>
</robot>"""
SPHERE = '<geom type="sphere" size=".1" mass="2"/>'


def mjcf(body: str, head: str = "", tail: str = "") -> str:
    return f'<mujoco model="m">{head}<worldbody>{body}</worldbody>{tail}</mujoco>'


TWO_HINGES = ('<body name="a" pos="0 0 1"><joint name="j1" type="hinge" pos="0 0 .3" '
              'axis="1 0 0"/><joint name="j2" type="hinge" pos="0 0 -.2" axis="0 1 0"/>'
              f'{SPHERE}</body>')
ONE_HINGE = ('<body name="a" pos="0 0 1"><joint name="j1" type="hinge" pos="0 0 .3"/>'
             f'{SPHERE}</body>')
HINGE = f'<body name="b"><joint name="j" type="hinge"/>{SPHERE}</body>'
STAND = ('<body name="stand" {pose}><geom type="box" size=".1 .1 .1" mass="2"/>'
         '<body name="arm" pos="0.1 0 0.2"><joint name="j" type="hinge" axis="0 1 0"/>'
         f'{SPHERE}</body></body>')
ARMED = f'<body name="b"><joint name="j" type="hinge" armature="0.03"/>{SPHERE}</body>'
TWO_TREES = HINGE + f'<body name="c"><joint name="k" type="hinge"/>{SPHERE}</body>'

#: (template, engine, model file, target, text with the defect, text without it).
CASES = [
    ("body_mass", "drake", "model.urdf", "foot", URDF.format(m=0, i=INERTIA),
     URDF.format(m=0.5, i=INERTIA)),
    # iDynTree makes the massless foot a frame and drops its inertia; with mass, a link
    ("link_inertia", "idyntree", "model.urdf", "foot", URDF.format(m=0, i=INERTIA),
     URDF.format(m=0.5, i=INERTIA)),
    ("total_mass", "drake", "model.xml", "", mjcf(HINGE, '<compiler settotalmass="10"/>'),
     mjcf(HINGE)),
    ("total_mass", "pinocchio", "model.xml", "",
     mjcf(HINGE, '<compiler settotalmass="10"/>'), mjcf(HINGE)),
    ("joint_position", "drake", "model.xml", "j1", mjcf(TWO_HINGES), mjcf(ONE_HINGE)),
    ("gravity", "pinocchio", "model.xml", "", mjcf(HINGE, '<option gravity="0 0 -3"/>'),
     mjcf(HINGE)),
    ("gravity", "drake", "model.xml", "",
     mjcf(HINGE, '<option><flag gravity="disable"/></option>'), mjcf(HINGE)),
    ("joint_count", "pinocchio", "model.xml", "", mjcf(TWO_TREES), mjcf(HINGE)),
    # a jointless root body's pose, which Pinocchio drops; at the origin it has none
    ("axis_line", "pinocchio", "model.xml", "j", mjcf(STAND.format(pose='pos="0.3 -0.2 0.5" '
                                                                     'euler="0 0 40"')),
     mjcf(STAND.format(pose=""))),
    # armature on a joint no actuator drives (Drake drops it); a <motor> keeps it
    ("armature", "drake", "model.xml", "j", mjcf(ARMED),
     mjcf(ARMED, "", '<actuator><motor joint="j"/></actuator>')),
]
#: The loader's case: (robot, link) with the defect (talos_legs counts its sole's 0.01 kg
#: twice on leg_left_6_joint) and without it (ur5's loader keeps the URDF's masses).
LOADER_CASES = {True: ("talos_legs", "leg_left_6_link"), False: ("ur5", "wrist_3_link")}
#: The modules a reproducer may import: the standard library's few, numpy, the engines.
ALLOWED = {"sys", "pathlib", "numpy", "xml.etree.ElementTree", "mujoco", "pinocchio",
           "example_robot_data", "idyntree.bindings",
           "pydrake.multibody.parsing", "pydrake.multibody.plant"}


def _write(folder: Path, template: str, engine: str, model: str, target: str,
           text: str) -> Path:
    folder.mkdir()
    (folder / model).write_text(text, encoding="utf-8")
    (folder / "reproduce.py").write_text(
        reproducer_script(template, engine, model, target, f"{engine} {template}",
                          versions()), encoding="utf-8")
    return folder


@pytest.fixture(scope="module")
def runs(tmp_path_factory: pytest.TempPathFactory) -> dict[tuple[object, bool], tuple[int, str]]:
    """(case, defect present) -> (exit code, stdout), all run at once (isolated: -I)."""
    base = tmp_path_factory.mktemp("reproducers")
    started = {}
    for i, (template, engine, model, target, bad, good) in enumerate(CASES):
        for present, text in ((True, bad), (False, good)):
            folder = _write(base / f"{i}-{present}", template, engine, model, target, text)
            started[i, present] = subprocess.Popen(
                [sys.executable, "-I", "reproduce.py"], cwd=folder, text=True,
                stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    for present, (name, link) in LOADER_CASES.items():
        text = Path(robot_record(name).urdf_path).read_text(encoding="utf-8")
        folder = base / f"loader-{present}"
        folder.mkdir()
        (folder / "model.urdf").write_text(text, encoding="utf-8")
        (folder / "reproduce.py").write_text(reproducer_script(
            "loader_mass", "example_robot_data", "model.urdf", link, "loader", versions(),
            loader=name), encoding="utf-8")
        started["loader", present] = subprocess.Popen(
            [sys.executable, "-I", "reproduce.py"], cwd=folder, text=True,
            stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    folder = _write(base / "broken", "total_mass", "pinocchio", "model.xml", "", "<mujoco/>")
    started["broken", True] = subprocess.Popen(
        [sys.executable, "-I", "reproduce.py"], cwd=folder, text=True,
        stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    out = {}
    for key, proc in started.items():
        stdout, stderr = proc.communicate(timeout=120)
        out[key] = (proc.returncode, stdout + stderr)
    return out


def test_every_template_has_a_case() -> None:
    assert {c[0] for c in CASES} | {"loader_mass"} == set(TEMPLATES)


def test_the_loader_reproducer_exits_1_on_talos_legs_and_0_on_ur5(runs) -> None:
    code, text = runs["loader", True]
    assert code == 1, text
    # The URDF's leg_left_6_link (1.59457 kg) and its fixed sole (0.01 kg), by hand.
    assert "1.60457" in text and "1.61457" in text
    code, text = runs["loader", False]
    assert code == 0, text


@pytest.mark.parametrize("i", range(len(CASES)), ids=[f"{c[0]}-{c[1]}" for c in CASES])
def test_reproducer_exits_1_with_the_defect_and_0_without(runs, i: int) -> None:
    code, text = runs[i, True]
    assert code == 1, text
    assert "DEFECT PRESENT" in text and "expected:" in text
    code, text = runs[i, False]
    assert code == 0, text
    assert "fixed: the values agree" in text


def test_a_model_that_does_not_load_exits_2_not_1(runs) -> None:
    """Exit 1 means the defect is present; a model without bodies is neither."""
    code, text = runs["broken", True]
    assert code == 2, text
    assert "could not measure" in text and "DEFECT PRESENT" not in text


def _imports(script: str) -> set[str]:
    found = set()
    for node in ast.walk(ast.parse(script)):
        if isinstance(node, ast.Import):
            found |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom):
            found.add(node.module or "")
    return found


@pytest.mark.parametrize("i", range(len(CASES) + 1),
                         ids=[f"{c[0]}-{c[1]}" for c in CASES] + ["loader_mass"])
def test_no_reproducer_imports_mtr_dyn(i: int) -> None:
    template, engine, model, target, _, _ = (
        CASES[i] if i < len(CASES)
        else ("loader_mass", "example_robot_data", "model.urdf", "l", "", ""))
    script = reproducer_script(template, engine, model, target, "s", versions(), loader="x")
    names = _imports(script)
    assert not any(n.split(".")[0] == "mtr_dyn" for n in names), names
    assert names <= ALLOWED, names - ALLOWED


def test_the_import_check_sees_an_import_of_mtr_dyn() -> None:
    assert "mtr_dyn.validation" in _imports("from mtr_dyn.validation import x\n")


def test_a_name_with_quotes_and_newlines_stays_a_literal() -> None:
    name = "j'\"\n__import__('os')"
    script = reproducer_script("joint_position", "drake", "model.xml", name,
                               "summary\nimport mtr_dyn", versions())
    tree = ast.parse(script)
    targets = [n.value.value for n in ast.walk(tree) if isinstance(n, ast.Assign)
               and any(getattr(t, "id", "") == "TARGET" for t in n.targets)]
    assert targets == [name]
    assert "mtr_dyn" not in _imports(script)
