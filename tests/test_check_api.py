"""``mtr_dyn.check(...)`` (the call behind ``mtr-dyn check``) and ``--format``.

Real runs on a textbook arm written out as URDF; a 1 % inertia error on our side
only (our ``load_source_model`` wrapped in the Implementations handed to the check)
for a disagreement.
Every run is in this process (one robot, or ``jobs=1``).
"""

from __future__ import annotations

import dataclasses
import functools
import json
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import mtr_dyn
from mtr_dyn import validation as cc
from mtr_dyn.cli.commands import main
from mtr_dyn.errors import ModelError, MtrDynError, StateError
from mtr_dyn.io.textbook import textbook_arms
from mtr_dyn.validation import sources
from mtr_dyn.validation.implementations import DEFAULT, Implementations
from mtr_dyn.validation.results import (
    QUANTITIES,
    Comparison,
    FindingRecord,
    RobotResult,
    pairs_of,
)

pytestmark = pytest.mark.engines

ARM = "planar_elbow"
SAMPLES = 2
#: What differs between two runs of the same check: the clock and how it was asked for.
RUN_SPECIFIC = ("date", "command")


def _write_arm(directory: Path, stem: str = ARM) -> Path:
    """The textbook arm as ``<stem>.urdf``, its robot named ``stem`` (rows are named by
    the model's <robot name>)."""
    path = directory / f"{stem}.urdf"
    path.write_text(mtr_dyn.to_urdf(textbook_arms()[ARM].replace(name=stem)))
    return path


def _without_clock(doc: dict[str, Any]) -> dict[str, Any]:
    out = {k: v for k, v in doc.items() if k not in RUN_SPECIFIC}
    out["robots"] = [{k: v for k, v in r.items() if k != "seconds"} for r in doc["robots"]]
    return out


def _inertia_broken_for(stem: str) -> Implementations:
    """Our model of the source named ``stem`` gets its last body's inertia 1 % larger."""
    original = DEFAULT.load_source_model

    def load(src, **kw):
        robot = original(src, **kw)
        if src.name != stem:
            return robot
        last = robot.bodies[-1]
        wrong = dataclasses.replace(last, inertia=np.asarray(last.inertia) * 1.01)
        return robot.replace(bodies=(*robot.bodies[:-1], wrong))

    return dataclasses.replace(DEFAULT, load_source_model=load)


def test_check_returns_the_document_of_the_cli(tmp_path, capsys) -> None:
    path = _write_arm(tmp_path)
    result = mtr_dyn.check(str(path), samples=SAMPLES)
    assert main(["check", "--urdf", str(path), "--samples", str(SAMPLES), "--json", "-"]) == 0
    cli_doc = json.loads(capsys.readouterr().out)
    assert _without_clock(result.to_json()) == _without_clock(cli_doc)
    assert result.status == "agree" and result.exit_code == 0


def test_check_result_holds_robot_results(tmp_path) -> None:
    good, bad = _write_arm(tmp_path, "good"), _write_arm(tmp_path, "bad")
    result = mtr_dyn.check(
        [good, str(bad)], samples=SAMPLES, implementations=_inertia_broken_for("bad")
    )
    assert [type(r) for r in result.robots] == [RobotResult, RobotResult]
    assert [r.status for r in result.robots] == ["agree", "disagree"]
    assert result.status == "disagree" and result.exit_code == 1
    assert all(isinstance(c, Comparison) for c in result.comparisons)
    assert len(result.comparisons) == sum(len(r.comparisons) for r in result.robots)
    assert all(isinstance(f, FindingRecord) for f in result.findings)
    assert any(f.kind == "quantity_disagrees" for f in result.findings)
    # The objects say what the document says.
    assert [r.to_json() for r in result.robots] == result.to_json()["robots"]
    assert result.to_json() is not result.to_json()  # a copy: editing it changes nothing
    assert "<failure" in result.to_junit() and "::error file=" in result.to_github()
    assert "| bad | ❌ disagree |" in result.to_markdown()


def test_check_a_standard_robot_with_selected_engines() -> None:
    result = mtr_dyn.check("panda", samples=SAMPLES, engines="pinocchio,mujoco")
    assert result.status == "agree" and [r.name for r in result.robots] == ["panda"]
    assert result.to_json()["implementations"] == ["mtr_dyn", "pinocchio", "mujoco"]
    assert {c.pair for c in result.comparisons} == set(
        pairs_of(["mtr_dyn", "pinocchio", "mujoco"])
    )


def test_check_an_mjcf_file() -> None:
    path = sources.SHIPPED_MJCF / "spherical_pendulums.xml"
    result = mtr_dyn.check(path, samples=SAMPLES, engines=["pinocchio", "mujoco"])
    assert result.robots[0].source == "mjcf" and result.robots[0].urdf_path == str(path)


@pytest.mark.parametrize(
    ("kwargs", "error", "words"),
    [
        ({"robot_or_path": "no_such_robot_here"}, MtrDynError, "no_such_robot_here"),
        ({"robot_or_path": "panda", "samples": 0}, StateError, "samples=0"),
        ({"robot_or_path": "panda", "seed": -1}, StateError, "seed=-1"),
        ({"robot_or_path": "panda", "engines": "pinocchio,nope"}, ModelError, "'nope'"),
        ({"robot_or_path": "panda", "srdf": "x.srdf"}, ModelError, "srdf"),
        ({"robot_or_path": []}, ModelError, "no robot"),
        ({"robot_or_path": "panda", "time_limit": 0}, StateError, "time_limit=0"),
        ({"robot_or_path": "panda", "time_limit": float("nan")}, StateError, "time_limit=nan"),
    ],
)
def test_bad_arguments_are_named(kwargs, error, words) -> None:
    with pytest.raises(error, match=words):
        mtr_dyn.check(**kwargs)


def test_a_broken_urdf_among_several_is_an_error_row(tmp_path) -> None:
    """Among several it is a row too, and the others are checked.
    The row is named by the <robot name> its start tag still gives, as a good file's
    is; a file with no readable root is named by its stem."""
    path = tmp_path / "broken.urdf"
    path.write_text("<robot name='r'><link name='a'>")
    empty = tmp_path / "empty.urdf"
    empty.write_text("")
    result = mtr_dyn.check([path, empty, "ur5"], samples=SAMPLES, engines="pinocchio")
    assert [(r.name, r.status) for r in result.robots] == [
        ("r", "error"), ("empty", "error"), ("ur5", "agree")]
    assert "broken.urdf" in result.robots[0].error
    assert result.exit_code == 1


def test_an_unknown_name_among_several_is_still_refused() -> None:
    with pytest.raises(MtrDynError, match="no_such_robot_here"):
        mtr_dyn.check(["ur5", "no_such_robot_here"], samples=SAMPLES)


def test_a_broken_urdf_alone_is_an_error_row_naming_the_file(tmp_path) -> None:
    path = tmp_path / "broken.urdf"
    path.write_text("<robot name='r'><link name='a'>")
    result = mtr_dyn.check(path, samples=SAMPLES, engines="pinocchio")
    (row,) = result.robots
    assert row.status == "error" and "broken.urdf" in row.error
    assert result.exit_code == 1


def test_a_model_file_that_is_not_there_raises_naming_it(tmp_path) -> None:
    with pytest.raises(ModelError, match="typo.urdf"):
        mtr_dyn.check(tmp_path / "typo.urdf")


# --------------------------------------------------------------------- --format --
def _cli(capsys, *args: str) -> tuple[int, str, str]:
    code = main(["check", *args])
    out = capsys.readouterr()
    return code, out.out, out.err


def test_format_json_is_the_json_document(tmp_path, capsys) -> None:
    path = str(_write_arm(tmp_path))
    code, out, err = _cli(capsys, "--urdf", path, "--samples", "2", "--format", "json")
    code2, out2, _ = _cli(capsys, "--urdf", path, "--samples", "2", "--json", "-")
    assert code == code2 == 0 and ARM in err  # the robot's line went to stderr
    assert _without_clock(json.loads(out)) == _without_clock(json.loads(out2))


def test_format_junit_github_markdown_on_stdout(tmp_path, capsys, monkeypatch) -> None:
    path = _write_arm(tmp_path)
    # The CLI's run_checks (looked up in mtr_dyn.validation) checks the broken model.
    broken = functools.partial(cc.run_checks, implementations=_inertia_broken_for(ARM))
    monkeypatch.setattr(cc, "run_checks", broken)
    monkeypatch.chdir(tmp_path)
    code, out, err = _cli(capsys, "--urdf", str(path), "--samples", "2", "--format", "junit")
    assert code == 1 and ARM in err and "disagree" in err
    root = ET.fromstring(out)
    # One failure per cause (issue 22): it stands for the failed pairs it lists.
    (failure,) = [c for c in root.iter("testcase") if c.find("failure") is not None]
    assert failure.get("name").startswith("cause::mtr_dyn:")
    listed = next(s for s in failure.find("failure").text.splitlines()
                  if s.startswith("quantities: "))
    n_pairs = listed.count("~")
    assert int(root.get("failures")) == 1
    assert int(root.get("tests")) == 10 * len(QUANTITIES) - n_pairs + 1

    code, out, _ = _cli(capsys, "--urdf", str(path), "--samples", "2", "--format", "github")
    assert code == 1 and out.startswith(f"::error file={ARM}.urdf,line=")

    code, out, _ = _cli(capsys, "--urdf", str(path), "--samples", "2", "--format", "markdown")
    assert code == 1 and f"| {ARM} | ❌ disagree |" in out


def test_format_text_is_unchanged(tmp_path, capsys) -> None:
    path = str(_write_arm(tmp_path))
    code, out, err = _cli(capsys, "--urdf", path, "--samples", "2")
    assert code == 0 and out.startswith(f"{ARM} ") and "# 1 robots in" in out and err == ""


def test_json_to_stdout_and_another_format_is_bad_input(tmp_path, capsys) -> None:
    path = str(_write_arm(tmp_path))
    code, out, err = _cli(capsys, "--urdf", path, "--json", "-", "--format", "junit")
    assert code == 2 and out == "" and "--json - and --format junit" in err


def test_format_choices_are_checked(capsys) -> None:
    code, _, err = _cli(capsys, "--robot", "panda", "--format", "xml")
    assert code == 2 and "invalid choice: 'xml'" in err


def test_check_names_rows_by_their_models_as_the_cli_does(tmp_path) -> None:
    """Two packages with the same robot in model.urdf: the rows are named by folder and
    stem, as ``mtr-dyn check FILE FILE`` names them; a URDF saved as .xml is told by its
    <robot> root and named by it."""
    text = mtr_dyn.to_urdf(textbook_arms()[ARM])
    paths = []
    for folder in ("pkg_a", "pkg_b"):
        (tmp_path / folder).mkdir()
        paths.append(tmp_path / folder / "model.urdf")
        paths[-1].write_text(text)
    as_xml = tmp_path / "arm.xml"
    as_xml.write_text(text.replace(f'<robot name="{ARM}"', '<robot name="xml_arm"', 1))
    result = mtr_dyn.check([*paths, as_xml], samples=1, engines="mujoco")
    assert [r.name for r in result.robots] == ["pkg_a/model", "pkg_b/model", "xml_arm"]
    assert all(r.source == "urdf" and r.status == "agree" for r in result.robots)
    out = tmp_path / "cli.json"
    argv = ["check", *map(str, paths), "--engines", "mujoco", "--samples", "1", "--json", str(out)]
    assert main(argv) == 0
    assert [r["name"] for r in json.loads(out.read_text())["robots"]] == [
        r.name for r in result.robots[:2]
    ]


def test_fails_is_the_decision_of_fail_on() -> None:
    from helpers.report_docs import all_agree, invalid_robot

    from mtr_dyn.check_api import CheckResult, fails, robot_result

    rows = [all_agree("fine"), invalid_robot("rod", "rod.urdf", 7)]
    result = CheckResult({"robots": rows}, [robot_result(r) for r in rows])
    assert result.status == "invalid" and result.exit_code == 1
    assert fails(result) and fails(result, "invalid") and fails(result, ["invalid"])
    assert not fails(result, "disagree,error,vacuous") and not fails(result, "none")
    with pytest.raises(ValueError, match="choose from"):
        fails(result, ["agree"])
