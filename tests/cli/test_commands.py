"""``mtr-dyn check`` end to end: exit codes, the JSON schema of issue 4, --jobs.

Exit codes: 0 when every selected robot agrees, 1 when any disagrees or cannot be
checked (its row has status "error" and the others still run), 2 on bad input
(one message on stderr naming the file, no traceback). Every run passes
``--jobs 1`` unless it tests the process pool: spawning workers costs seconds.
"""

from __future__ import annotations

import json
import math
import time
from pathlib import Path

import pytest
from helpers.invalid_models import TRIANGLE_URDF

from mtr_dyn.cli.commands import main
from mtr_dyn.validation.results import IMPLEMENTATIONS, REFERENCE_ENGINES, pairs_of
from mtr_dyn.validation.vote import VERDICTS

pytestmark = pytest.mark.engines

QUANTITIES = {
    "mass_matrix",
    "bias_forces",
    "gravity",
    "coriolis",
    "inverse_dynamics",
    "forward_dynamics",
    "gravity_derivatives",
    "inverse_dynamics_derivatives",
    "forward_dynamics_derivatives",
    "jacobian",
    "kinetic_energy",
    "potential_energy",
}
#: The pairs of the three implementations every environment of the tests has; a row's
#: own pairs are those of its ``engines_loaded`` (up to 10 with Drake and iDynTree).
PAIRS = {"mtr_dyn~pinocchio", "mtr_dyn~mujoco", "pinocchio~mujoco"}

_INERTIA = '<inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/>'

# A two-link arm whose tip has no mass: MuJoCo refuses to compile it ("mass and
# inertia of moving bodies must be larger than mjMINVAL"), the others load it.
MASSLESS_TIP_URDF = f"""<?xml version="1.0"?>
<robot name="massless_tip">
  <link name="base"><inertial><mass value="1.0"/>{_INERTIA}</inertial></link>
  <link name="arm"><inertial><origin xyz="0 0 0.3"/><mass value="1.0"/>{_INERTIA}</inertial></link>
  <link name="tip"><inertial><mass value="0.0"/>
    <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="arm"/>
    <axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <joint name="j2" type="revolute"><parent link="arm"/><child link="tip"/>
    <origin xyz="0 0 0.5"/><axis xyz="1 0 0"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
</robot>
"""

# MuJoCo compiles this one but disagrees: the com of link2 is 5e-7 m off its origin
# with identity principal axes, which MuJoCo's compiler treats as "same frame" and
# its kinematics then drops (see tests/validation/test_crosscheck_random.py, MUJOCO_SAMEFRAME).
SPHERE = '<inertia ixx="0.0625" ixy="0" ixz="0" iyy="0.0625" iyz="0" izz="0.0625"/>'
SAMEFRAME_URDF = f"""<?xml version="1.0"?>
<robot name="sameframe">
  <link name="link0"><inertial><mass value="1.0"/>{SPHERE}</inertial></link>
  <link name="link1"><inertial><mass value="1.0"/>{SPHERE}</inertial></link>
  <link name="link2"><inertial><origin xyz="5e-07 0 0"/><mass value="1.0"/>{SPHERE}</inertial>
  </link>
  <joint name="joint1" type="revolute"><parent link="link0"/><child link="link1"/>
    <axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="100" velocity="10"/></joint>
  <joint name="joint2" type="revolute"><parent link="link1"/><child link="link2"/>
    <origin xyz="0.5 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="100" velocity="10"/></joint>
</robot>
"""


def _write(tmp_path: Path, name: str, text: str) -> Path:
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


def _run(tmp_path: Path, *args: str) -> tuple[int, dict]:
    out = tmp_path / "results.json"
    code = main(["check", *args, "--json", str(out)])
    return code, json.loads(out.read_text())


def _assert_schema(doc: dict) -> None:
    """The JSON shape issue 4 asks for (more fields are allowed)."""
    assert isinstance(doc["versions"], dict) and doc["versions"]
    assert {"pinocchio", "mujoco", "drake", "idyntree", "numpy"} <= set(doc["versions"])
    assert set(doc["engines"]) == set(REFERENCE_ENGINES)
    for e in doc["engines"].values():
        assert set(e) == {"selected", "installed", "version", "message"}
        assert (e["message"] is None) == e["installed"]
    assert doc["implementations"][0] == "mtr_dyn"
    assert isinstance(doc["seed"], int) and isinstance(doc["samples"], int)
    assert isinstance(doc["robots"], list) and doc["robots"]
    for r in doc["robots"]:
        assert isinstance(r["name"], str) and isinstance(r["source"], str)
        assert isinstance(r["nq"], int) and isinstance(r["nv"], int)
        assert r["status"] in ("agree", "disagree", "error", "invalid")
        assert r["error"] is None or isinstance(r["error"], str)
        assert (r["error"] is None) == (r["status"] not in ("error", "invalid"))
        assert set(r["engines_loaded"]) <= set(IMPLEMENTATIONS)
        assert all(isinstance(why, str) and why for why in r["engines_absent"].values())
        assert not set(r["engines_loaded"]) & set(r["engines_absent"])
        for v in r["votes"]:
            assert v["verdict"] in VERDICTS and isinstance(v["text"], str)
        for c in r["comparisons"]:
            assert c["quantity"] in QUANTITIES and c["pair"] in pairs_of(r["engines_loaded"])
            for key in ("max_abs", "max_rel", "tolerance"):
                assert isinstance(c[key], float) and math.isfinite(c[key])
            assert isinstance(c["passed"], bool)
            assert c["passed"] == (c["max_rel"] <= c["tolerance"])
        for f in r["findings"]:
            assert isinstance(f["kind"], str) and isinstance(f["detail"], str)
            assert f["body"] is None or isinstance(f["body"], str)


def test_panda_agrees_and_json_has_the_schema(tmp_path: Path) -> None:
    code, doc = _run(tmp_path, "--robot", "panda", "--samples", "3", "--seed", "5", "--jobs", "1")
    assert code == 0
    _assert_schema(doc)
    assert doc["seed"] == 5 and doc["samples"] == 3
    (r,) = doc["robots"]
    assert (r["name"], r["source"], r["status"], r["error"]) == (
        "panda",
        "example-robot-data",
        "agree",
        None,
    )
    assert (r["nq"], r["nv"]) == (9, 9)
    from helpers.expected_pairs import expected_comparisons, unavailable_pairs

    assert PAIRS <= set(pairs_of(r["engines_loaded"]))
    got = sorted((c["quantity"], c["pair"]) for c in r["comparisons"])
    assert got == expected_comparisons(r)
    skipped = sorted((n["quantity"], n["pair"]) for n in r["not_compared"])
    assert skipped == sorted(set(unavailable_pairs(r)))
    assert all(n["reason"] for n in r["not_compared"])
    # The file is strict JSON: no NaN or Infinity anywhere.
    json.dumps(doc, allow_nan=False)


def test_urdf_mujoco_refuses_exits_1_without_fix_inertias(tmp_path: Path) -> None:
    path = _write(tmp_path, "massless_tip.urdf", MASSLESS_TIP_URDF)
    code, doc = _run(
        tmp_path, "--urdf", str(path), "--samples", "2", "--jobs", "1", "--no-fix-inertias"
    )
    assert code == 1
    _assert_schema(doc)
    (r,) = doc["robots"]
    assert r["status"] == "error" and "mjMINVAL" in r["error"]
    # The row names the option that would let the engines be compared.
    assert "--fix-inertias" in r["error"]
    refused = [f for f in r["findings"] if f["kind"] == "mujoco_refused"]
    assert len(refused) == 1 and refused[0]["body"] == "tip"


def test_fix_inertias_is_the_default_and_recorded(tmp_path: Path) -> None:
    """Bare `check` and `make report` judge alike: the refusal stays a finding, the
    engines are compared on the raw inertias, and what cannot be compared (forward
    dynamics with a massless tip: D is singular) is listed, not counted as agreement."""
    path = _write(tmp_path, "massless_tip.urdf", MASSLESS_TIP_URDF)
    code, doc = _run(tmp_path, "--urdf", str(path), "--samples", "2", "--jobs", "1")
    (r,) = doc["robots"]
    kinds = {f["kind"] for f in r["findings"]}
    assert {"mujoco_refused", "mujoco_raw_inertias"} <= kinds
    assert r["status"] == "agree" and code == 0
    skipped = {(n["quantity"], n["pair"]) for n in r["not_compared"]}
    assert {("forward_dynamics", p) for p in PAIRS} <= skipped
    assert not any(c["quantity"] == "forward_dynamics" for c in r["comparisons"])


def test_urdf_that_disagrees_exits_1(tmp_path: Path) -> None:
    path = _write(tmp_path, "sameframe.urdf", SAMEFRAME_URDF)
    code, doc = _run(tmp_path, "--urdf", str(path), "--samples", "3", "--jobs", "1")
    assert code == 1
    _assert_schema(doc)
    (r,) = doc["robots"]
    assert r["status"] == "disagree" and r["error"] is None
    failed = {(c["quantity"], c["pair"]) for c in r["comparisons"] if not c["passed"]}
    # MuJoCo against the other two; mtr_dyn and Pinocchio agree on the mass matrix.
    assert ("mass_matrix", "pinocchio~mujoco") in failed
    assert ("mass_matrix", "mtr_dyn~mujoco") in failed
    assert ("mass_matrix", "mtr_dyn~pinocchio") not in failed
    assert any(f["kind"] == "quantity_disagrees" for f in r["findings"])


def test_a_broken_urdf_alone_is_an_error_row_with_its_reason(tmp_path: Path) -> None:
    """Issue 21: a refused model is an error row, the JSON written (exit 1), even as
    the run's only model; exit 2 is for bad usage."""
    path = _write(tmp_path, "broken.urdf", '<robot name="broken"><link name="a"></robot>')
    code, doc = _run(tmp_path, "--urdf", str(path), "--samples", "2")
    assert code == 1
    (row,) = doc["robots"]
    assert (row["name"], row["status"]) == ("broken", "error")
    assert str(path) in row["error"] and "Traceback" not in row["error"]


def test_a_model_file_that_is_not_there_exits_2_with_one_message(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = tmp_path / "typo.urdf"
    out = tmp_path / "results.json"
    code = main(["check", "--urdf", str(path), "--samples", "2", "--json", str(out)])
    assert code == 2
    err = capsys.readouterr().err
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert str(path) in lines[0]
    assert "Traceback" not in err
    assert not out.exists()


@pytest.mark.parametrize(
    "argv",
    [
        ["check", "--urdf", "{bad}", "--format", "github"],  # a model path that is not there
        ["check", "--robot", "{bad}", "--format", "github"],  # an unknown robot
        ["check", "--urdf", "x.urdf", "--format", "github", "{bad}"],  # a stray argument
    ],
)
def test_a_users_text_on_stderr_cannot_run_a_workflow_command(
    argv: list[str], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """GitHub runs any log line that starts with ``::``: a file name with a line break
    and ``::error::`` in it must reach stderr as one escaped line (it used to print
    ``::error::pwned.urdf: cannot read file`` on a line of its own)."""
    bad = str(tmp_path / "x") + "\n::error::pwned.urdf"
    code = main([a.replace("{bad}", bad) for a in argv])
    assert code == 2
    err = capsys.readouterr().err
    assert "pwned" in err
    assert not any(line.lstrip().startswith("::") for line in err.splitlines()), err


def test_one_bad_robot_does_not_stop_the_others(tmp_path: Path) -> None:
    bad = _write(tmp_path, "massless_tip.urdf", MASSLESS_TIP_URDF)
    args = ["--robot", "ur5", "--urdf", str(bad), "--robot", "panda"]
    code, doc = _run(tmp_path, *args, "--samples", "2", "--jobs", "1", "--no-fix-inertias")
    assert code == 1
    _assert_schema(doc)
    status = {r["name"]: r["status"] for r in doc["robots"]}
    assert status == {"massless_tip": "error", "ur5": "agree", "panda": "agree"}
    bad_row = next(r for r in doc["robots"] if r["name"] == "massless_tip")
    assert bad_row["error"]


def _max_rel(doc: dict) -> dict[tuple[str, str, str], float]:
    return {
        (r["name"], c["quantity"], c["pair"]): c["max_rel"]
        for r in doc["robots"]
        for c in r["comparisons"]
    }


def test_jobs_2_equals_jobs_1(tmp_path: Path) -> None:
    args = ["--robot", "ur5", "--robot", "solo12", "--robot", "kinova", "--samples", "3"]
    code1, doc1 = _run(tmp_path, *args, "--jobs", "1")
    code2, doc2 = _run(tmp_path, *args, "--jobs", "2")
    assert code1 == code2 == 0
    assert [r["name"] for r in doc1["robots"]] == [r["name"] for r in doc2["robots"]]
    assert _max_rel(doc1) == _max_rel(doc2)  # exactly: same states, same arithmetic
    timing = {"seconds"}
    for r1, r2 in zip(doc1["robots"], doc2["robots"], strict=True):
        assert {k: v for k, v in r1.items() if k not in timing} == {
            k: v for k, v in r2.items() if k not in timing
        }


def test_threads_2_equals_threads_1(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """``--threads 2`` splits our evaluation of 513 samples in two and changes no bit."""
    from mtr_dyn.compiled import threads as batch_threads

    # The robot is checked in a worker forked from this process: the spy sees the
    # split there and writes it down, since a list here would not grow.
    log = tmp_path / "splits.txt"
    log.write_text("")
    real = batch_threads.state_slices

    def spy(B, parts):
        with log.open("a") as f:
            f.write(f"{parts}\n")
        return real(B, parts)

    monkeypatch.setattr(batch_threads, "state_slices", spy)
    args = ["--robot", "double_pendulum", "--samples", "513", "--engines", "pinocchio"]
    code1, doc1 = _run(tmp_path, *args, "--jobs", "1", "--threads", "1")
    assert log.read_text() == ""
    code2, doc2 = _run(tmp_path, *args, "--jobs", "1", "--threads", "2")
    assert log.read_text() == "2\n"  # the run really went over two threads
    assert code1 == code2 == 0
    timing = {"seconds"}
    for r1, r2 in zip(doc1["robots"], doc2["robots"], strict=True):
        assert {k: v for k, v in r1.items() if k not in timing} == {
            k: v for k, v in r2.items() if k not in timing
        }


@pytest.mark.timeout(120)
def test_panda_10000_samples_finishes(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    t0 = time.perf_counter()
    code, doc = _run(tmp_path, "--robot", "panda", "--samples", "10000", "--jobs", "1")
    seconds = time.perf_counter() - t0
    assert code == 0
    (r,) = doc["robots"]
    assert all(len(c["rel_per_sample"]) == 10000 for c in r["comparisons"])
    with capsys.disabled():
        print(f"\nmtr-dyn check --robot panda --samples 10000: {seconds:.1f} s")


# ------------------------------------------- a run is never lost (issue 21) --
def test_several_models_one_refused_one_crashing_drake_write_their_rows(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """A refused file among several is an error row (exit 1, not 2) and the JSON is
    written; Drake's SystemExit on a massless welded body leaves that row compared
    without Drake; ``mtr_dyn.check`` gives the same rows."""
    from helpers import crashing_engines as ce

    import mtr_dyn

    broken = tmp_path / "broken.urdf"
    broken.write_text('<robot name="broken"><link name="a"></robot>')
    welded = ce.write_mjcf(tmp_path, "welded", ce.WELDED_MASSLESS_MJCF).urdf_path
    small = ce.write_mjcf(tmp_path, "small", ce.SMALL_MJCF).urdf_path
    out = tmp_path / "r.json"
    engines = "mujoco,drake"
    code = main([
        "check", "--urdf", str(broken), "--mjcf", welded, "--mjcf", small,
        "--engines", engines, "--samples", "2", "--jobs", "1", "--json", str(out),
    ])
    capsys.readouterr()
    assert code == 1
    rows = json.loads(out.read_text())["robots"]
    assert [(r["name"], r["status"]) for r in rows] == [
        ("broken", "error"), ("welded", "agree"), ("small", "agree")
    ]
    assert "broken.urdf" in rows[0]["error"]
    absent = rows[1]["engines_absent"]["drake"]
    assert absent.startswith("compared without Drake: Drake raised SystemExit")
    assert "mass > 0" in absent
    assert {c["pair"] for c in rows[1]["comparisons"]} == {"mtr_dyn~mujoco"}
    api = mtr_dyn.check([broken, welded, small], engines=engines, samples=2).to_json()
    assert [_without_times(r) for r in api["robots"]] == [_without_times(r) for r in rows]


def _without_times(row: dict) -> dict:
    return {k: v for k, v in row.items() if k != "seconds"}


#: What the stand-in report writer sleeps (s): long against the rest of a one-robot run's
#: printing, so a figure that leaves the writing out is below it.
WRITE_S = 1.5


def test_the_reports_time_is_wall_time_with_the_writing(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    """Issue 22: "report printed 16.5 s after 34.7 s of wall time". The figure counts
    the check, the faults and the writing, and is at most the wall time measured
    around the command."""
    import re
    import time

    import mtr_dyn.report as report

    def slow_write(doc, out):
        time.sleep(WRITE_S)
        out.mkdir(parents=True, exist_ok=True)
        (out / "index.html").write_text("<html></html>")
        return out / "index.html"

    monkeypatch.setattr(report, "write_report", slow_write)
    start = time.perf_counter()
    code = main(["report", "--robot", "ur5", "--samples", "1", "--no-faults",
                 "--engines", "pinocchio", "--out", str(tmp_path / "out")])
    wall = time.perf_counter() - start
    assert code == 0
    printed = float(re.search(r"robots in ([0-9.]+) s", capsys.readouterr().out).group(1))
    assert WRITE_S <= printed <= wall + 0.05  # one decimal printed


MASSLESS_FOOT_URDF = f"""<?xml version="1.0"?>
<robot name="footed">
  <link name="base"><inertial><mass value="1.0"/>{_INERTIA}</inertial></link>
  <link name="leg"><inertial><origin xyz="0 0 0.3"/><mass value="1.0"/>{_INERTIA}</inertial></link>
  <link name="foot"><inertial><mass value="0.0"/>
    <inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/></inertial></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="leg"/>
    <axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <joint name="f" type="fixed"><parent link="leg"/><child link="foot"/>
    <origin xyz="0 0 0.5"/></joint>
</robot>
"""


def test_check_bundle_writes_a_reproducer_per_defect(tmp_path: Path) -> None:
    """Drake makes the massless foot 1 kg: the catalogue names it, and --bundle writes
    its folder, minimised to the foot, with a reproducer that exits 1."""
    pytest.importorskip("pydrake")
    path = _write(tmp_path, "footed.urdf", MASSLESS_FOOT_URDF)
    bundle = tmp_path / "bundle"
    code, doc = _run(tmp_path, "--urdf", str(path), "--engines", "drake", "--samples", "2",
                     "--jobs", "1", "--bundle", str(bundle))
    assert code == 1
    (d,) = doc["defects"]
    assert (d["id"], d["bodies"]) == ("drake-massless_link_mass", {"footed": ["foot"]})
    assert d["bundle"]["exit"] == 1 and d["bundle"]["bodies_after"] == 1
    folder = bundle / "drake-massless_link_mass"
    assert sorted(p.name for p in folder.iterdir()) == ["README.md", "model.urdf",
                                                        "reproduce.py"]


def test_bundle_lines_keep_a_hostile_robot_name_on_one_line(tmp_path: Path, monkeypatch,
                                                            capsys) -> None:
    import sys

    from mtr_dyn.cli import commands
    from mtr_dyn.validation.defects import bundle

    hostile = "r\n::error::owned"
    monkeypatch.setattr(bundle, "write_bundle", lambda doc, folder: [
        {"id": "drake-x", "robot": hostile, "bodies_before": 3, "bodies_after": 1,
         "exit": 1}])
    doc = {"defects": [{"id": "drake-x"}]}
    commands._write_bundle(doc, tmp_path / "b", sys.stderr)
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "\n::error::" not in err
    assert doc["defects"][0]["bundle"]["robot"] == hostile


# ------------------------------------------------------------- invalid models --
#: Pinocchio and MuJoCo: the two engines every environment of the tests has.
TWO_ENGINES = ("--engines", "pinocchio,mujoco")


def _line_of(text: str, needle: str) -> int:
    """1-based line of the first line holding ``needle`` (counted, not parsed)."""
    return next(i for i, ln in enumerate(text.splitlines(), 1) if needle in ln)


def test_an_invalid_model_exits_1_in_every_format_though_the_engines_agree(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from mtr_dyn.formats import render

    path = _write(tmp_path, "bad_rod.urdf", TRIANGLE_URDF)
    code, doc = _run(tmp_path, str(path), "--samples", "2", "--jobs", "1", *TWO_ENGINES)
    text = capsys.readouterr().out
    _assert_schema(doc)
    (r,) = doc["robots"]
    assert code == 1 and (r["status"], r["compared_status"]) == ("invalid", "agree")
    assert all(c["passed"] for c in r["comparisons"])
    (f,) = [f for f in r["findings"] if f["severity"] == "error"]
    line = _line_of(TRIANGLE_URDF, '<link name="upper">')
    assert (f["kind"], f["body"], f["file"], f["line"]) == (
        "inertia_triangle_inequality", "upper", str(path), line)
    (row_line,) = [ln for ln in text.splitlines() if ln.startswith("bad_rod ")]
    assert "invalid  " in row_line and "inertia_triangle_inequality on 'upper'" in row_line
    assert f"::error file={path},line={line}," in render(doc, "github")
    assert 'type="invalid"' in render(doc, "junit")
    assert "1 invalid" in render(doc, "markdown").splitlines()[0]


def test_fail_on_chooses_what_fails_the_run(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = _write(tmp_path, "bad_rod.urdf", TRIANGLE_URDF)
    base = ["check", str(path), "--samples", "2", "--jobs", "1", *TWO_ENGINES]
    assert main([*base, "--fail-on", "disagree,error,vacuous", "--format", "github"]) == 0
    # The outputs still say what was found: only the exit status follows --fail-on.
    assert "::error " in capsys.readouterr().out
    assert main([*base, "--fail-on", "none"]) == 0
    assert main([*base, "--fail-on", "invalid"]) == 1
    assert main([*base, "--fail-on", "agree"]) == 2
    assert "choose from disagree, vacuous, error, invalid, warning" in capsys.readouterr().err


def test_allegros_four_inertias_make_it_invalid_at_their_lines(tmp_path: Path) -> None:
    from mtr_dyn.io.registry import robot_record

    code, doc = _run(tmp_path, "--robot", "allegro_right_hand", "--samples", "2", "--jobs", "1",
                     "--engines", "pinocchio,mujoco,drake")
    (r,) = doc["robots"]
    assert code == 1 and r["status"] == "invalid" and r["compared_status"] == "agree"
    errors = [f for f in r["findings"] if f["severity"] == "error"]
    assert {f["kind"] for f in errors} == {"inertia_triangle_inequality"}
    urdf = Path(robot_record("allegro_right_hand").urdf_path).read_text(encoding="utf-8")
    assert sorted((f["body"], f["line"]) for f in errors) == sorted(
        (b, _line_of(urdf, f'<link name="{b}">'))
        for b in ("link_3.0", "link_7.0", "link_11.0", "link_15.0")
    )
    assert main(["check", "--robot", "allegro_right_hand", "--samples", "2", "--jobs", "1",
                 "--engines", "pinocchio,mujoco,drake", "--fail-on", "disagree"]) == 0
