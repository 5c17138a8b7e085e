"""``mtr-dyn compare A B``: exit codes, --map, --rtol, --json -, --markdown, --help
(issue 23, section 1)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from helpers.model_pairs import arm_mjcf, arm_urdf, mujoco_export, write

from mtr_dyn.cli.commands import main


def _files(tmp_path: Path, **edits: object) -> tuple[str, str]:
    return (write(tmp_path / "a.urdf", arm_urdf()),
            write(tmp_path / "b.urdf", arm_urdf(**edits)))


def test_the_same_file_exits_0(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    a, _ = _files(tmp_path)
    assert main(["compare", a, a, "--samples", "2"]) == 0
    assert capsys.readouterr().out.splitlines()[-1].startswith("EQUIVALENT: ")


def test_an_edit_exits_1_and_is_named_first(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    a, b = _files(tmp_path, j2_xyz="0.005 0.05 0.4")
    assert main(["compare", a, b, "--samples", "2"]) == 1
    lines = capsys.readouterr().out.splitlines()
    assert "joint 'j2' origin_translation differs by 5.000e-03 m" in lines[2]
    assert lines[-1].startswith("DIFFERENT: ")


def test_a_urdf_against_a_hand_written_mjcf_exits_0(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    a = write(tmp_path / "a.urdf", arm_urdf())
    b = write(tmp_path / "b.xml", arm_mjcf())
    assert main(["compare", a, b, "--samples", "2"]) == 0


def test_a_renamed_joint_exits_2_naming_it_and_0_with_map(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    a = write(tmp_path / "a.urdf", arm_urdf())
    b = write(tmp_path / "b.urdf", arm_urdf(names={"j3": "slide"}))
    assert main(["compare", a, b, "--samples", "2"]) == 2
    out = capsys.readouterr().out
    assert "only in A: 'j3'" in out and "only in B: 'slide'" in out
    assert "--map j3=slide" in out and "quantities: not compared" in out
    assert main(["compare", a, b, "--samples", "2", "--map", "j3=slide"]) == 0


@pytest.mark.parametrize(
    "extra",
    [["--rtol", "inf"], ["--rtol", "0"], ["--rtol", "1"], ["--rtol", "nan"],
     ["--rtol", "x"], ["--samples", "0"], ["--seed", "-1"], ["--map", "j1"],
     ["--map", "nope=j1"],
     ["--engine", "nope"], ["--package-path", "p=/no/such/folder"]],
)
def test_bad_options_exit_2(tmp_path: Path, extra: list[str]) -> None:
    a, _ = _files(tmp_path)
    assert main(["compare", a, a, *extra]) == 2


def test_a_missing_file_exits_2_naming_it(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    a, _ = _files(tmp_path)
    assert main(["compare", a, str(tmp_path / "gone.xml")]) == 2
    assert "gone.xml" in capsys.readouterr().err


def test_a_refused_file_exits_2_with_the_readers_reason(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    a, _ = _files(tmp_path)
    bad = write(tmp_path / "bad.urdf", '<robot name="x"><link')
    assert main(["compare", a, bad]) == 2
    err = capsys.readouterr().err
    assert "bad.urdf" in err and "XML" in err
    (tmp_path / "folder.urdf").mkdir()
    assert main(["compare", a, str(tmp_path / "folder.urdf")]) == 2
    assert "not a file" in capsys.readouterr().err


def test_json_to_stdout_is_only_json(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    a, b = _files(tmp_path, l2_mass="3.0")
    assert main(["compare", a, b, "--samples", "2", "--json", "-"]) == 1
    captured = capsys.readouterr()
    doc = json.loads(captured.out)
    assert doc["exit_code"] == 1 and doc["differences"][0]["field"] == "mass"
    assert doc["quantities"]["mass_matrix"]["max_rel"] > 0
    assert "DIFFERENT" in captured.err  # the text went to stderr


def test_json_of_bad_input_says_not_compared(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    a, _ = _files(tmp_path)
    assert main(["compare", a, str(tmp_path / "gone.urdf"), "--json", "-"]) == 2
    doc = json.loads(capsys.readouterr().out)
    assert doc["status"] == "not compared" and "gone.urdf" in doc["reason"]


def test_json_and_markdown_files(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    a, b = _files(tmp_path, j1_damping="0.3")
    out_json, out_md = tmp_path / "r.json", tmp_path / "r.md"
    code = main(["compare", a, b, "--samples", "2", "--json", str(out_json),
                 "--markdown", str(out_md)])
    assert code == 1
    assert json.loads(out_json.read_text())["differences"][0]["field"] == "damping"
    md = out_md.read_text()
    assert md.startswith("### Model comparison: different")
    assert "| joint | j1 | damping | 0.1 | 0.3 |" in md
    assert capsys.readouterr().out.splitlines()[-1].startswith("DIFFERENT")


def test_an_output_that_cannot_be_written_exits_2(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    a, _ = _files(tmp_path)
    assert main(["compare", a, a, "--samples", "1", "--markdown",
                 str(tmp_path / "no" / "such" / "r.md")]) == 2
    assert "cannot write" in capsys.readouterr().err


def test_help_is_its_own_with_the_exit_codes(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["compare", "--help"]) == 0
    out = capsys.readouterr().out
    assert "usage: mtr-dyn compare" in out and "exit codes:" in out and "--map" in out


@pytest.mark.engines
def test_mujocos_export_exits_1_by_default_and_0_at_rtol_1e_4(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from mtr_dyn.io.registry import robot_record

    urdf = str(robot_record("ur5").urdf_path)
    exported = mujoco_export(urdf, tmp_path)
    assert main(["compare", urdf, exported, "--samples", "4"]) == 1
    assert main(["compare", urdf, exported, "--samples", "4", "--rtol", "1e-4"]) == 0


def test_floating_base_applies_to_a_urdf_side_only(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """--floating-base reads a URDF with a free-flying base; an MJCF states its own (the
    hand-written arm has none), so the pair then differs in kind of state: exit 2,
    said; without the flag the two are the same robot."""
    base = ('<link name="base"><inertial><mass value="1"/><inertia ixx="0.01" iyy="0.01" '
            'izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>')
    text = arm_urdf().replace('<link name="world"/>', base).replace('"world"', '"base"')
    a = write(tmp_path / "a.urdf", text)  # a root that can float (not 'world')
    b = write(tmp_path / "b.xml", arm_mjcf())
    assert main(["compare", a, a, "--samples", "2", "--floating-base"]) == 0
    capsys.readouterr()
    assert main(["compare", a, b, "--samples", "2", "--floating-base"]) == 2
    out = capsys.readouterr().out
    assert "A has floating base and B has not" in out
    assert main(["compare", a, b, "--samples", "2"]) == 0
