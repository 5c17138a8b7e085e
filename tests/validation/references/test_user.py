"""Frozen references of a user's own model (``references update --urdf/--mjcf``,
``references verify`` with the drift report, ``mtr_dyn.references``)."""

from __future__ import annotations

import json
import re
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import mtr_dyn
from mtr_dyn.cli.commands import main
from mtr_dyn.io.textbook import textbook_arms
from mtr_dyn.validation.references.schema import REF_QUANTITIES

pytest.importorskip("pinocchio")
pytest.importorskip("mujoco")

#: The edit of the issue's "Done when": one link's inertia scaled by 1 %.
EDIT_FACTOR = 1.01
#: The link that is edited (a middle link, so that the mass matrix sees it).
EDITED_LINK_INDEX = 1


def _arm_urdf(folder: Path) -> Path:
    """A textbook 3-dof arm written as a user's URDF ``my_arm.urdf``, its robot named
    ``my_arm`` (the reference file is named by the robot)."""
    arms = textbook_arms()
    name = next(n for n in sorted(arms) if arms[n].nv == 3)
    path = folder / "my_arm.urdf"
    path.write_text(mtr_dyn.to_urdf(arms[name].replace(name="my_arm")))
    return path


def _link_names(urdf: Path) -> list[str]:
    return re.findall(r'<link name="([^"]+)"', urdf.read_text())


def _scale_one_inertia(urdf: Path, index: int, factor: float) -> str:
    """Scale every inertia entry of the ``index``-th ``<inertia>`` element; returns the
    name of the link it belongs to."""
    text = urdf.read_text()
    matches = list(re.finditer(r"<inertia ([^/]*)/>", text))
    m = matches[index]
    attrs = re.sub(
        r'(i[xyz]{2})="([^"]+)"', lambda a: f'{a[1]}="{float(a[2]) * factor!r}"', m[1]
    )
    urdf.write_text(text[: m.start(1)] + attrs + text[m.end(1) :])
    owner = [n for n in re.finditer(r'<link name="([^"]+)"', text) if n.start() < m.start()]
    return owner[-1][1]


def _freeze(tmp_path: Path, *extra: str) -> tuple[Path, Path]:
    urdf = _arm_urdf(tmp_path)
    refs = tmp_path / "refs"
    assert main(["references", "update", "--urdf", str(urdf), "--dir", str(refs), *extra]) == 0
    return urdf, refs


def _verify_json(refs: Path, capsys, *extra: str) -> tuple[int, dict]:
    capsys.readouterr()
    code = main(["references", "verify", "--dir", str(refs), "--json", "-", *extra])
    out = capsys.readouterr().out
    return code, json.loads(out)  # with --json -, stdout is the JSON only


def _body_of_link(urdf: Path, link: str) -> str:
    robot = mtr_dyn.load_urdf(str(urdf))
    return next(b.name for b in robot.bodies if link in b.links)


# ------------------------------------------------------------------ done when --
def test_a_users_robot_frozen_edited_and_verified(tmp_path, capsys):
    urdf, refs = _freeze(tmp_path)
    doc = json.loads((refs / "my_arm.json").read_text())
    assert {"mtr_dyn", "pinocchio", "mujoco"} <= set(doc["values"])
    assert doc["provenance"]["model_file"] == "../my_arm.urdf"
    code, report = _verify_json(refs, capsys)
    assert (code, report["drifts"]) == (0, [])

    link = _scale_one_inertia(urdf, EDITED_LINK_INDEX, EDIT_FACTOR)
    body = _body_of_link(urdf, link)
    code, report = _verify_json(refs, capsys)
    assert code == 1
    kinds = {d["kind"] for d in report["drifts"]}
    assert kinds == {"model_file"}
    file_drift = next(d for d in report["drifts"] if d["quantity"] is None)
    assert file_drift["where"] == body
    assert "inertia" in file_drift["detail"] and "model changed" in file_drift["detail"]
    # The 1 % edit of every entry is 1e-2 relative of that body's inertia.
    (diff,) = report["differences"]["my_arm"]
    assert (diff["element"], diff["name"], diff["field"]) == ("body", body, "inertia")
    assert diff["amount"] == pytest.approx(EDIT_FACTOR - 1, rel=1e-6)
    mm = [d for d in report["drifts"] if d["quantity"] == "mass_matrix"]
    assert {d["engine"] for d in mm} >= {"mtr_dyn", "pinocchio", "mujoco"}
    dofs = set(doc["layout"]["dof_names"])
    assert all(set(d["where"].split(",")) <= dofs and d["max_rel"] > 1e-6 for d in mm)


def test_an_engine_drift_names_the_engine_and_the_dof_pair(tmp_path, capsys):
    _, refs = _freeze(tmp_path)
    path = refs / "my_arm.json"
    doc = json.loads(path.read_text())
    doc["values"]["pinocchio"]["mass_matrix"][2][1][2] *= 1 + 1e-6
    path.write_text(json.dumps(doc))
    code, report = _verify_json(refs, capsys)
    assert code == 1
    (drift,) = report["drifts"]
    dofs = doc["layout"]["dof_names"]
    assert (drift["kind"], drift["engine"], drift["quantity"]) == (
        "engine", "pinocchio", "mass_matrix"
    )
    assert drift["where"] == f"{dofs[1]},{dofs[2]}"
    assert 1e-8 < drift["max_rel"] < 1e-5
    assert "same model" in drift["detail"]


def test_our_drift_is_reported_as_ours(tmp_path):
    import dataclasses

    from mtr_dyn.validation.implementations import DEFAULT

    _, refs = _freeze(tmp_path)
    real = DEFAULT.evaluate_ours

    def drifted(robot, q, v, a, tau, *args, **kw):
        out = real(robot, q, v, a, tau, *args, **kw)
        out["gravity"] = out["gravity"] * (1 + 1e-7)
        return out

    ours_drifted = dataclasses.replace(DEFAULT, evaluate_ours=drifted, recipe=None)
    report = mtr_dyn.references.verify(refs, implementations=ours_drifted)
    assert report.exit_code == 1
    (drift,) = report.to_json()["drifts"]
    assert (drift["kind"], drift["engine"], drift["quantity"]) == ("ours", "mtr_dyn", "gravity")
    # The real implementations, handed nothing: the same files are unchanged.
    assert mtr_dyn.references.verify(refs).exit_code == 0


def test_update_never_replaces_other_values_without_force(tmp_path, capsys):
    urdf, refs = _freeze(tmp_path)
    path = refs / "my_arm.json"
    before = path.read_bytes()
    capsys.readouterr()
    assert main(["references", "update", "--urdf", str(urdf), "--dir", str(refs)]) == 0
    assert "unchanged" in capsys.readouterr().out
    assert path.read_bytes() == before
    _scale_one_inertia(urdf, EDITED_LINK_INDEX, EDIT_FACTOR)
    assert main(["references", "update", "--urdf", str(urdf), "--dir", str(refs)]) == 1
    out = capsys.readouterr().out
    assert "--force" in out and "the model changed: body" in out
    # The quantities that moved with the model: one line each, naming every engine.
    assert len([ln for ln in out.splitlines() if " mass_matrix moved " in ln]) == 1
    assert path.read_bytes() == before
    assert main(["references", "update", "--urdf", str(urdf), "--dir", str(refs), "--force"]) == 0
    assert path.read_bytes() != before
    assert main(["references", "verify", "--dir", str(refs)]) == 0


def test_a_file_that_is_not_a_reference_is_exit_2(tmp_path, capsys):
    _, refs = _freeze(tmp_path)
    (refs / "notes.json").write_text('{"hello": 1}')
    code, report = _verify_json(refs, capsys)
    assert code == 2 and report["status"] == "bad input"
    assert any("notes.json" in e for e in report["errors"])


def test_a_missing_model_file_is_exit_1(tmp_path, capsys):
    urdf, refs = _freeze(tmp_path)
    urdf.unlink()
    code, report = _verify_json(refs, capsys)
    assert code == 1 and report["errors"] == []
    (drift,) = report["drifts"]
    assert drift["where"] == "provenance.model_file" and "does not exist" in drift["detail"]


def test_own_tolerances_are_named_used_and_shown(tmp_path, capsys):
    _, refs = _freeze(tmp_path)
    path = refs / "my_arm.json"
    doc = json.loads(path.read_text())
    doc["values"]["mujoco"]["mass_matrix"][0][0][0] *= 1 + 1e-6
    doc["tolerances"] = {"mass_matrix": 1e-4}
    doc["tolerance_reason"] = "MuJoCo agrees on this model only to 1e-6"
    path.write_text(json.dumps(doc))
    code, report = _verify_json(refs, capsys)
    assert code == 0
    assert report["tolerances"]["my_arm"]["values"] == {"mass_matrix": 1e-4}
    main(["references", "verify", "--dir", str(refs)])
    assert "only to 1e-6" in capsys.readouterr().out
    del doc["tolerance_reason"]
    path.write_text(json.dumps(doc))
    code, report = _verify_json(refs, capsys)
    assert code == 2 and "tolerance_reason" in report["errors"][0]


def test_rtol_loosens_the_default_tolerance(tmp_path, capsys):
    _, refs = _freeze(tmp_path)
    path = refs / "my_arm.json"
    doc = json.loads(path.read_text())
    doc["values"]["mujoco"]["gravity"][0][1] *= 1 + 1e-6
    path.write_text(json.dumps(doc))
    assert _verify_json(refs, capsys)[0] == 1
    assert _verify_json(refs, capsys, "--rtol", "1e-4")[0] == 0


def test_the_library_calls_are_the_cli(tmp_path):
    urdf = _arm_urdf(tmp_path)
    refs = tmp_path / "refs"
    first = mtr_dyn.references.freeze(urdf, refs, samples=2)
    assert first.written and first.exit_code == 0
    assert mtr_dyn.references.verify(refs).exit_code == 0
    _scale_one_inertia(urdf, EDITED_LINK_INDEX, EDIT_FACTOR)
    refused = mtr_dyn.references.freeze(urdf, refs, samples=2)
    assert refused.refused and not refused.written and refused.exit_code == 1
    report = mtr_dyn.references.verify(refs)
    assert report.exit_code == 1
    assert {d.kind for d in report.drifts} == {"model_file"}
    assert "mass_matrix" in report.text()
    assert json.loads(json.dumps(report.to_json()))["status"] == "changed"


def test_an_mjcf_model_is_frozen_and_verified(tmp_path, capsys):
    from mtr_dyn.validation.sources import SHIPPED_MJCF

    model = tmp_path / "pendulums.xml"
    shutil.copy(SHIPPED_MJCF / "spherical_pendulums.xml", model)
    refs = tmp_path / "refs"
    assert main(["references", "update", "--mjcf", str(model), "--dir", str(refs)]) == 0
    # Named by the model (<mujoco model="spherical_pendulums">), not the file's stem.
    doc = json.loads((refs / "spherical_pendulums.json").read_text())
    assert doc["robot"] == "spherical_pendulums"
    assert doc["provenance"]["model_kind"] == "mjcf" and "mujoco" in doc["values"]
    assert _verify_json(refs, capsys)[0] == 0


def test_a_floating_base_with_srdf_is_frozen(tmp_path, capsys):
    urdf = _arm_urdf(tmp_path)
    srdf = tmp_path / "my_arm.srdf"
    joint = re.findall(r'<joint name="([^"]+)" type="revolute"', urdf.read_text())[0]
    srdf.write_text(
        f'<robot name="a"><rotor_params><joint name="{joint}" mass="0" gear_ratio="1"/>'
        '</rotor_params></robot>'
    )
    refs = tmp_path / "refs"
    args = ["references", "update", "--urdf", str(urdf), "--srdf", str(srdf),
            "--floating-base", "--dir", str(refs)]
    assert main(args) == 0
    doc = json.loads((refs / "my_arm.json").read_text())
    assert doc["layout"]["floating_base"] and doc["layout"]["nv"] == 9
    assert doc["provenance"]["srdf_file"] == "../my_arm.srdf"
    assert _verify_json(refs, capsys)[0] == 0
    # With no rotor inertia the gear ratio changes no armature: bytes, not dynamics.
    srdf.write_text(srdf.read_text().replace('gear_ratio="1"', 'gear_ratio="2"'))
    code, report = _verify_json(refs, capsys)
    assert code == 0 and "SRDF's bytes changed" in report["notes"]["my_arm"][0]
    srdf.write_text(srdf.read_text().replace('mass="0"', 'mass="0.25"'))
    code, report = _verify_json(refs, capsys)
    assert code == 1
    (diff,) = report["differences"]["my_arm"]
    # armature = rotor inertia x gear ratio² = 0.25 x 2² (the SRDF's rotor_params)
    assert (diff["name"], diff["field"], diff["amount"]) == (joint, "armature", 1.0)
    assert any("SRDF's bytes changed" in d["detail"] for d in report["drifts"])


def test_model_options_are_refused_with_the_wrong_action(tmp_path, capsys):
    urdf = _arm_urdf(tmp_path)
    assert main(["references", "verify", "--urdf", str(urdf), "--dir", str(tmp_path)]) == 2
    assert main(["references", "update", "--urdf", str(urdf)]) == 2
    assert "--dir" in capsys.readouterr().err


def test_import_mtr_dyn_imports_no_engine():
    code = (
        "import sys, mtr_dyn; assert 'mtr_dyn.references' not in sys.modules; "
        "r = mtr_dyn.references; "
        "assert not any(m.split('.')[0] in ('pinocchio', 'mujoco', 'pydrake', 'idyntree') "
        "for m in sys.modules); print(r.freeze.__name__, r.verify.__name__)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True)
    assert out.stdout.split() == ["freeze", "verify"]


def test_worst_place_names_the_dof_pair_and_the_link_row():
    from mtr_dyn.validation.references.drift import worst_place

    a = np.zeros((2, 3, 3))
    b = a.copy()
    b[1, 2, 0] = 1.0
    assert worst_place("mass_matrix", a, b, ["q1", "q2", "q3"], []) == "q3,q1"
    j = np.zeros((1, 12, 2))
    k = j.copy()
    k[0, 10, 1] = 1.0
    assert worst_place("jacobian", j, k, ["q1", "q2"], ["l1", "l2"]) == "l2 wy,q2"


def test_a_bad_rtol_is_bad_input(tmp_path, capsys):
    _, refs = _freeze(tmp_path)
    report = mtr_dyn.references.verify(refs, rtol=-1.0)  # the CLI refuses it at the parser
    assert report.exit_code == 2 and "--rtol" in report.errors[0]


def test_a_damaged_user_reference_is_one_error(tmp_path, capsys):
    _, refs = _freeze(tmp_path)
    path = refs / "my_arm.json"
    doc = json.loads(path.read_text())
    doc["values"] = "x"
    path.write_text(json.dumps(doc))
    code, report = _verify_json(refs, capsys)
    assert code == 2 and "my_arm.json" in report["errors"][0]


def test_builtin_references_verify_through_the_drift_report(capsys):
    from mtr_dyn.validation.references.dirs import find_references_dir

    refs = find_references_dir()
    code, report = _verify_json(refs, capsys, "--robot", "ur5")
    assert (code, report["robots"], report["drifts"]) == (0, ["ur5"], [])


def test_a_moved_builtin_reference_is_one_fail_in_the_drift_report(tmp_path, capsys):
    """A format-1 file whose stored gravity is 1 % off, verified through the drift
    report (--json): its own FAIL line once, never followed by an "ok" for it."""
    import shutil

    from mtr_dyn.validation.references.dirs import find_references_dir

    refs = tmp_path / "refs"
    refs.mkdir()
    shutil.copy(find_references_dir() / "double_pendulum_continuous.json", refs)
    path = refs / "double_pendulum_continuous.json"
    doc = json.loads(path.read_text())
    doc["values"]["pinocchio"]["gravity"] = (
        np.asarray(doc["values"]["pinocchio"]["gravity"]) * 1.01).tolist()
    path.write_text(json.dumps(doc))
    capsys.readouterr()
    code = main(["references", "verify", "--dir", str(refs), "--json", str(tmp_path / "r.json")])
    lines = capsys.readouterr().out.splitlines()
    assert code == 1
    mentions = [line for line in lines if line.split()[1:2] == ["double_pendulum_continuous"]]
    assert [m.split()[0] for m in mentions] == ["FAIL"], lines
    assert any("gravity" in line for line in lines)


def test_report_links_each_robot_to_its_reference_drift(tmp_path, monkeypatch) -> None:
    """``mtr-dyn report --references DIR``: the row of a robot whose frozen values moved
    links to its drift, which names the body; an unchanged one says so."""
    urdf, refs = _freeze(tmp_path)
    out = tmp_path / "report"
    monkeypatch.chdir(tmp_path)
    args = ["report", "--urdf", str(urdf), "--samples", "2", "--no-faults", "--out", str(out),
            "--references", str(refs)]
    assert main(args) == 0
    html = (out / "index.html").read_text(encoding="utf-8")
    assert "ref ok" in html and 'id="reference-drift"' in html
    link = _scale_one_inertia(urdf, EDITED_LINK_INDEX, 1.01)
    body = _body_of_link(urdf, link)
    assert main(args) == 0
    html = (out / "index.html").read_text(encoding="utf-8")
    doc = json.loads((out / "results.json").read_text(encoding="utf-8"))
    assert doc["references"]["status"] == "changed"
    assert any(d["where"] == body for d in doc["references"]["drifts"])
    assert 'class="drift moved" href="#drift-0"' in html and body in html
    assert main([*args[:-1], str(tmp_path / "nowhere")]) == 2


def test_update_name_names_the_robot_and_its_file(tmp_path, capsys):
    """``references update --name``: the robot and its file take the name given; without
    it the model's own name (<robot name>), whatever the file is called; --name is
    usage of update --urdf/--mjcf only."""
    urdf = _arm_urdf(tmp_path)
    model = tmp_path / "model.urdf"
    shutil.copy(urdf, model)
    refs = tmp_path / "refs"
    args = ["references", "update", "--urdf", str(model), "--dir", str(refs)]
    assert main([*args, "--name", "left arm"]) == 0
    assert main(args) == 0
    assert sorted(p.name for p in refs.iterdir()) == ["left arm.json", "my_arm.json"]
    named = json.loads((refs / "left arm.json").read_text())
    own = json.loads((refs / "my_arm.json").read_text())
    assert (named["robot"], own["robot"]) == ("left arm", "my_arm")
    # The name seeds the states, as it does the check's row of that name.
    from mtr_dyn.validation.sampling import robot_seed

    assert named["provenance"]["robot_seed"] == robot_seed(0, "left arm")
    assert _verify_json(refs, capsys)[0] == 0
    capsys.readouterr()
    assert main(["references", "verify", "--dir", str(refs), "--name", "x"]) == 2
    assert "unrecognized arguments: --name" in capsys.readouterr().err  # update's only
    assert main([*args, "--name", " "]) == 2
    assert "the name is empty" in capsys.readouterr().err


def test_a_name_from_the_model_file_stays_in_the_folder(tmp_path):
    """A <robot name> may hold "/", "\\" or a line break (&#10;): its reference file
    stays in the folder, on one line, and verifies under the name as read."""
    urdf = _arm_urdf(tmp_path)
    text = urdf.read_text().replace('name="my_arm"', 'name="../up/&#10;arm"', 1)
    urdf.write_text(text)
    refs = tmp_path / "refs"
    assert main(["references", "update", "--urdf", str(urdf), "--dir", str(refs)]) == 0
    (path,) = refs.iterdir()
    assert path.name == ".._up__arm.json"
    assert json.loads(path.read_text())["robot"] == "../up/\narm"
    report = mtr_dyn.references.verify(refs)
    assert report.exit_code == 0
    # The name's line break is shown as \n: the report stays a header and a summary.
    assert report.text().splitlines() == ["ok   ../up/\\narm",
                                          "# 1 reference files verified: unchanged"]


# ------------------------------------------------ issue 23: references that mean it --
#: A joint origin moved by 5 mm (the issue's first drift).
ORIGIN_SHIFT_M = 0.005
#: An axis tilted by 0.1 rad about the x axis.
AXIS_TILT_RAD = 0.1
#: The installed engines (all five: ours and the four references) must be there for the
#: grouping test to say anything.
ALL_ENGINES = ("mtr_dyn", "pinocchio", "mujoco", "drake", "idyntree")


@pytest.fixture(scope="module")
def frozen_arm(tmp_path_factory) -> Path:
    """The 3-dof arm frozen once with every installed engine (``arm/my_arm.urdf`` and
    ``arm/refs/my_arm.json``); each test works on its own copy (:func:`_copy_arm`)."""
    folder = tmp_path_factory.mktemp("arm")
    urdf = _arm_urdf(folder)
    assert mtr_dyn.references.freeze(urdf, folder / "refs").written
    return folder


def _copy_arm(frozen: Path, tmp_path: Path) -> tuple[Path, Path]:
    """A private copy of the frozen arm: (its URDF, its refs folder)."""
    shutil.copytree(frozen, tmp_path / "arm")
    return tmp_path / "arm" / "my_arm.urdf", tmp_path / "arm" / "refs"


def _verify_text(refs: Path, capsys, *extra: str) -> tuple[int, str]:
    capsys.readouterr()
    code = main(["references", "verify", "--dir", str(refs), *extra])
    return code, capsys.readouterr().out


def _edit_joint(urdf: Path, joint: str, old: str, new: str) -> None:
    """Replace ``old`` by ``new`` inside the ``<joint name=joint>`` element only."""
    text = urdf.read_text()
    start = text.index(f'<joint name="{joint}"')
    end = text.index("</joint>", start)
    part = text[start:end]
    assert old in part, (old, part)
    urdf.write_text(text[:start] + part.replace(old, new, 1) + text[end:])


def _differences(report: dict) -> list[dict]:
    return report["differences"]["my_arm"]


def test_a_moved_joint_origin_is_named_with_its_amount(frozen_arm, tmp_path, capsys):
    urdf, refs = _copy_arm(frozen_arm, tmp_path)
    _edit_joint(urdf, "joint3", '<origin xyz="1.0 0.0 0.0"', '<origin xyz="1.005 0.0 0.0"')
    code, report = _verify_json(refs, capsys)
    assert code == 1
    (diff,) = _differences(report)
    assert (diff["element"], diff["name"], diff["field"], diff["unit"]) == (
        "joint", "joint3", "origin_translation", "m")
    assert diff["amount"] == pytest.approx(ORIGIN_SHIFT_M, rel=1e-9)
    _, text = _verify_text(refs, capsys)
    assert "joint 'joint3' origin_translation changed by 5.000e-03 m" in text
    assert "no body" not in text


def test_a_tilted_axis_is_named_with_its_angle(frozen_arm, tmp_path, capsys):
    urdf, refs = _copy_arm(frozen_arm, tmp_path)
    tilted = f'<axis xyz="0.0 {-float(np.sin(AXIS_TILT_RAD))!r} {float(np.cos(AXIS_TILT_RAD))!r}"'
    _edit_joint(urdf, "joint2", '<axis xyz="0.0 0.0 1.0"', tilted)
    code, report = _verify_json(refs, capsys)
    assert code == 1
    (diff,) = _differences(report)
    assert (diff["name"], diff["field"], diff["unit"]) == ("joint2", "axis", "rad")
    assert diff["amount"] == pytest.approx(AXIS_TILT_RAD, rel=1e-9)
    assert "joint 'joint2' axis changed by 1.000e-01 rad" in _verify_text(refs, capsys)[1]


def test_an_edited_limit_is_named_not_a_bare_hash_failure(frozen_arm, tmp_path, capsys):
    urdf, refs = _copy_arm(frozen_arm, tmp_path)
    _edit_joint(urdf, "joint1", 'lower="-3.141592653589793"', 'lower="-1.5"')
    code, report = _verify_json(refs, capsys)
    assert code == 1
    (diff,) = _differences(report)
    assert (diff["name"], diff["field"]) == ("joint1", "lower")
    assert diff["amount"] == pytest.approx(np.pi - 1.5, rel=1e-12)
    # A limit is not in D, C, g or J: no quantity moved, and none is said to.
    assert not [d for d in report["drifts"] if d["quantity"] is not None]
    text = _verify_text(refs, capsys)[1]
    assert "joint 'joint1' lower changed by 1.642e+00 rad" in text


def test_a_drift_is_one_line_per_quantity_across_engines(frozen_arm, tmp_path, capsys):
    urdf, refs = _copy_arm(frozen_arm, tmp_path)
    doc = json.loads((refs / "my_arm.json").read_text())
    assert set(doc["values"]) == set(ALL_ENGINES), doc["engines_absent"]
    _edit_joint(urdf, "joint3", '<origin xyz="1.0 0.0 0.0"', '<origin xyz="1.005 0.0 0.0"')
    _, text = _verify_text(refs, capsys)
    moved = [line for line in text.splitlines() if " moved " in line]
    quantities = [q for q in REF_QUANTITIES if any(f" {q} moved " in ln for ln in moved)]
    # One line per quantity that moved (not 5 engines x 4 quantities), each naming all.
    assert len(moved) == len(quantities) >= 2
    assert all(", ".join(ALL_ENGINES) in line for line in moved)


def test_a_visual_comment_or_formatting_edit_verifies_with_a_note(frozen_arm, tmp_path,
                                                                  capsys):
    urdf, refs = _copy_arm(frozen_arm, tmp_path)
    text = urdf.read_text().replace(
        '<link name="link3"/>',
        '<link name="link3">\n  <visual><geometry><box size="1 1 1"/></geometry></visual>\n'
        '  <collision><geometry><sphere radius="0.1"/></geometry></collision>\n</link>')
    head, rest = text.split("\n", 1)  # the XML declaration stays first
    urdf.write_text(f"{head}\n<!-- a comment -->\n" + rest.replace("  ", "    "))
    code, out = _verify_text(refs, capsys)
    assert code == 0, out
    assert "the model file's bytes changed (sha256" in out and "its dynamics did not" in out
    assert out.splitlines()[0].startswith("ok")



def _tamper(refs: Path, edit) -> dict:
    path = refs / "my_arm.json"
    doc = json.loads(path.read_text())
    edit(doc)
    path.write_text(json.dumps(doc))
    return doc


def _fail_keys(report: dict) -> set[str]:
    """The keys of the reference-file FAILs (kind ``reference_file``, ``where`` the key)."""
    return {d["where"] for d in report["drifts"] if d["kind"] == "reference_file"}


def _swap_dofs(doc: dict) -> None:
    names = doc["layout"]["dof_names"]
    names[0], names[1] = names[1], names[0]


def _forge_version(doc: dict) -> None:
    doc["provenance"]["versions"]["pinocchio"] = "0.0.1"


def _claim_absent(doc: dict) -> None:
    del doc["values"]["pinocchio"]
    doc["engines_absent"]["pinocchio"] = "not installed: pip install pin"


def _drop_quantity(doc: dict) -> None:
    del doc["values"]["mujoco"]["gravity"]


def _heavier_body(doc: dict) -> None:
    doc["bodies"][1]["mass"] *= 1.5


TAMPERINGS = {
    "values": lambda d: d.update(values={}),
    "values.mtr_dyn": lambda d: d["values"].pop("mtr_dyn"),
    "values.mujoco.gravity": _drop_quantity,
    "values.pinocchio": lambda d: d.update(values={"mtr_dyn": d["values"]["mtr_dyn"]}),
    "engines_absent.pinocchio": _claim_absent,
    "bodies": _heavier_body,
    "layout.dof_names": _swap_dofs,
    "robot": lambda d: d.update(robot="your_arm"),
    "provenance.versions.pinocchio": _forge_version,
}


@pytest.mark.parametrize("key", sorted(TAMPERINGS))
def test_a_tampered_file_fails_naming_the_key(frozen_arm, tmp_path, capsys, key):
    _, refs = _copy_arm(frozen_arm, tmp_path)
    doc = _tamper(refs, TAMPERINGS[key])
    code, report = _verify_json(refs, capsys)
    assert code == 1, report
    assert key in _fail_keys(report), report["drifts"]
    out = _verify_text(refs, capsys)[1]
    assert out.splitlines()[0].startswith("FAIL") and key in out
    if key == "layout.dof_names":
        a, b = doc["layout"]["dof_names"][:2]
        assert f"{a!r} and {b!r}" in out or f"{b!r} and {a!r}" in out
    if key == "provenance.versions.pinocchio":
        assert "re-freeze" in out and "0.0.1" in out


def test_a_renamed_robot_with_its_file_renamed_fails(frozen_arm, tmp_path, capsys):
    """The ``robot`` key and the file name both edited: the model's own name (no
    ``--name`` given) is still my_arm."""
    _, refs = _copy_arm(frozen_arm, tmp_path)
    _tamper(refs, lambda d: d.update(robot="your_arm"))
    (refs / "my_arm.json").rename(refs / "your_arm.json")
    code, out = _verify_text(refs, capsys)
    assert code == 1 and "robot" in out and "'my_arm'" in out


def test_a_given_name_is_not_a_renamed_robot(tmp_path, capsys):
    urdf = _arm_urdf(tmp_path)
    refs = tmp_path / "refs"
    mtr_dyn.references.freeze(urdf, refs, name="left", engines=[])
    assert json.loads((refs / "left.json").read_text())["provenance"]["name_given"] is True
    assert _verify_text(refs, capsys)[0] == 0


def test_a_model_edited_with_its_hash_and_body_table_fails_on_our_values(frozen_arm,
                                                                         tmp_path, capsys):
    """The stored model, its hash and body table edited together (and the file too):
    ours recomputed from the stored model no longer give the stored values."""
    from mtr_dyn.model.canonical import dynamics_sha256, robot_from_canonical
    from mtr_dyn.validation.references.user import compact_bodies

    urdf, refs = _copy_arm(frozen_arm, tmp_path)

    def edit(doc):
        doc["model"]["bodies"][2]["mass"] *= 1.5
        robot = robot_from_canonical(doc["model"], name="my_arm")
        doc["provenance"]["dynamics_sha256"] = dynamics_sha256(robot)
        doc["bodies"] = json.loads(json.dumps(compact_bodies(robot)))

    _tamper(refs, edit)
    code, report = _verify_json(refs, capsys)
    assert code == 1 and "values.mtr_dyn" in _fail_keys(report), report["drifts"]


def test_a_stored_model_that_does_not_hash_to_its_hash_fails(frozen_arm, tmp_path, capsys):
    _, refs = _copy_arm(frozen_arm, tmp_path)
    _tamper(refs, lambda d: d["model"]["joints"][0].update(damping=0.5))
    code, report = _verify_json(refs, capsys)
    assert code == 1 and "provenance.dynamics_sha256" in _fail_keys(report)


@pytest.mark.parametrize("rtol", ["inf", "nan", "0", "1", "-0.1", "2"])
def test_an_rtol_outside_zero_one_is_bad_input(frozen_arm, tmp_path, capsys, rtol):
    _, refs = _copy_arm(frozen_arm, tmp_path)
    capsys.readouterr()
    code = main(["references", "verify", "--dir", str(refs), f"--rtol={rtol}"])
    said = capsys.readouterr()
    assert code == 2 and "--rtol" in said.err and said.out == ""  # the parser's refusal
    assert mtr_dyn.references.verify(refs, rtol=float(rtol)).exit_code == 2
    with pytest.raises(mtr_dyn.references.ReferenceFileError, match="rtol"):
        mtr_dyn.references.freeze(refs.parent / "my_arm.urdf", refs, rtol=float(rtol))


def _included_arm(folder: Path) -> Path:
    """A 2-hinge MJCF arm whose forearm (and its mass) lives in an ``<include>``d file."""
    (folder / "forearm.xml").write_text(
        '<mujocoinclude>\n  <body name="forearm" pos="0 0 -0.5">\n'
        '    <joint name="elbow" type="hinge" axis="0 1 0"/>\n'
        '    <inertial pos="0 0 -0.2" mass="0.5" diaginertia="0.01 0.01 0.0005"/>\n'
        "  </body>\n</mujocoinclude>\n")
    main_file = folder / "inc_arm.xml"
    main_file.write_text(
        '<mujoco model="inc_arm">\n  <worldbody>\n    <body name="upper">\n'
        '      <joint name="shoulder" type="hinge" axis="0 1 0" armature="0.01"/>\n'
        '      <inertial pos="0 0 -0.25" mass="1.0" diaginertia="0.02 0.02 0.001"/>\n'
        '      <include file="forearm.xml"/>\n    </body>\n  </worldbody>\n</mujoco>\n')
    return main_file


def test_an_edit_in_an_included_file_names_the_body_and_the_file(tmp_path, capsys):
    model = _included_arm(tmp_path)
    refs = tmp_path / "refs"
    assert main(["references", "update", "--mjcf", str(model), "--dir", str(refs)]) == 0
    doc = json.loads((refs / "inc_arm.json").read_text())
    assert [f["file"] for f in doc["provenance"]["included_files"]] == ["../forearm.xml"]
    inc = tmp_path / "forearm.xml"
    inc.write_text(inc.read_text().replace('mass="0.5"', 'mass="0.6"'))
    code, report = _verify_json(refs, capsys)
    assert code == 1
    (diff,) = report["differences"]["inc_arm"]
    assert (diff["element"], diff["name"], diff["field"]) == ("body", "forearm", "mass")
    assert diff["amount"] == pytest.approx(0.1, rel=1e-9)
    assert {d["kind"] for d in report["drifts"]} == {"model_file"}
    out = _verify_text(refs, capsys)[1]
    assert "forearm.xml" in out and "ours" not in out
    assert "gives other values at the same model" not in out


def test_an_edited_armature_is_named(tmp_path, capsys):
    model = _included_arm(tmp_path)
    refs = tmp_path / "refs"
    mtr_dyn.references.freeze(model, refs, engines=[])
    model.write_text(model.read_text().replace('armature="0.01"', 'armature="0.02"'))
    code, report = _verify_json(refs, capsys)
    assert code == 1
    (diff,) = report["differences"]["inc_arm"]
    assert (diff["name"], diff["field"]) == ("shoulder", "armature")
    assert diff["amount"] == pytest.approx(0.01, rel=1e-9)


def test_a_missing_model_file_is_one_fail_and_others_still_drift(tmp_path, capsys):
    urdf, refs = _freeze(tmp_path)
    other = tmp_path / "other"
    other.mkdir()
    model = _included_arm(other)
    mtr_dyn.references.freeze(model, refs, engines=[])
    model.write_text(model.read_text().replace('armature="0.01"', 'armature="0.02"'))
    urdf.unlink()
    code, out = _verify_text(refs, capsys)
    assert code == 1, out
    mine = [line for line in out.splitlines() if "my_arm" in line]
    assert mine[0].startswith("FAIL my_arm") and not any(ln.startswith("ok") for ln in mine)
    assert sum(ln.startswith("FAIL") for ln in mine) == 1
    assert sum("does not exist" in ln for ln in out.splitlines()) == 1
    assert "armature" in out


def test_a_format_2_file_verifies_as_before_with_a_note(frozen_arm, tmp_path, capsys):
    _, refs = _copy_arm(frozen_arm, tmp_path)

    def to_format_2(doc):
        doc["format"] = 2
        del doc["model"]
        for key in ("dynamics_sha256", "included_files", "name_given"):
            del doc["provenance"][key]

    _tamper(refs, to_format_2)
    code, out = _verify_text(refs, capsys)
    assert code == 0, out
    (note,) = [ln for ln in out.splitlines() if "format 2" in ln]
    assert "dynamics hash" in note and "references update" in note


def test_alike_engine_drifts_at_the_same_model_are_one_line(frozen_arm, tmp_path, capsys):
    """The model did not change, two engines' stored gravity is off by the same factor:
    one ``engine`` line naming both (and ours untouched)."""
    _, refs = _copy_arm(frozen_arm, tmp_path)

    def edit(doc):
        for engine in ("pinocchio", "mujoco"):
            doc["values"][engine]["gravity"] = (
                np.asarray(doc["values"][engine]["gravity"]) * (1 + 1e-6)).tolist()

    _tamper(refs, edit)
    code, out = _verify_text(refs, capsys)
    assert code == 1
    (line,) = [ln for ln in out.splitlines() if " moved " in ln]
    assert "engine gravity moved 1.0e-06 relative in pinocchio, mujoco" in line
    assert "same model" in line


def test_a_bytes_only_change_is_refrozen_without_force(frozen_arm, tmp_path):
    urdf, refs = _copy_arm(frozen_arm, tmp_path)
    path = refs / "my_arm.json"
    before = json.loads(path.read_text())
    urdf.write_text(urdf.read_text().replace("<robot ", "<!-- reformatted -->\n<robot ", 1))
    report = mtr_dyn.references.freeze(urdf, refs)
    assert report.written and not report.changes
    after = json.loads(path.read_text())
    assert after["provenance"]["model_sha256"] != before["provenance"]["model_sha256"]
    assert after["provenance"]["dynamics_sha256"] == before["provenance"]["dynamics_sha256"]
    assert mtr_dyn.references.freeze(urdf, refs).written is False  # now: unchanged


def test_a_format_2_file_is_refrozen_only_with_force(frozen_arm, tmp_path):
    urdf, refs = _copy_arm(frozen_arm, tmp_path)
    _tamper(refs, lambda d: d.update(format=2))
    refused = mtr_dyn.references.freeze(urdf, refs)
    assert refused.refused and "format 2" in refused.text()
    assert mtr_dyn.references.freeze(urdf, refs, force=True).written
    assert json.loads((refs / "my_arm.json").read_text())["format"] == 3


def test_engines_left_out_are_said_so(tmp_path, capsys):
    """``freeze(engines=[...])``: each installed engine left out is in engines_absent as
    not selected, which verify accepts; every other reference engine is accounted for."""
    from mtr_dyn.validation.references.user import NOT_SELECTED
    from mtr_dyn.validation.results import REFERENCE_ENGINES

    urdf = _arm_urdf(tmp_path)
    refs = tmp_path / "refs"
    mtr_dyn.references.freeze(urdf, refs, engines=["mujoco"])
    doc = json.loads((refs / "my_arm.json").read_text())
    assert set(doc["values"]) == {"mtr_dyn", "mujoco"}
    assert set(doc["engines_absent"]) == set(REFERENCE_ENGINES) - {"mujoco"}
    assert doc["engines_absent"]["pinocchio"] == NOT_SELECTED
    assert _verify_text(refs, capsys)[0] == 0


def test_a_fixed_bases_mass_is_no_change_of_the_dynamics(tmp_path, capsys):
    """A body welded to the world enters no equation of motion: its mass edited is a
    change of the file's bytes only (and its row is in no body table)."""
    urdf = _arm_urdf(tmp_path)
    base = ('<link name="body0">\n    <inertial><mass value="4.0"/>'
            '<inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial>')
    urdf.write_text(urdf.read_text().replace('<link name="body0">', base, 1))
    refs = tmp_path / "refs"
    mtr_dyn.references.freeze(urdf, refs, engines=[])
    assert _verify_text(refs, capsys)[0] == 0
    urdf.write_text(urdf.read_text().replace('<mass value="4.0"/>', '<mass value="6.0"/>'))
    code, out = _verify_text(refs, capsys)
    assert code == 0 and "its dynamics did not" in out
