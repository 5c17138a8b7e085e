"""The first hour of a new user (issue 10): engine messages, vacuous robots, output
paths checked before the run, bad options as exit 2, and the small CLI promises.

Every test here failed on the code before issue 10. Runs use ``--jobs 1`` and few
samples unless the process pool itself is tested.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from helpers.paths import ROOT

from mtr_dyn.cli import commands as cli
from mtr_dyn.cli.commands import main
from mtr_dyn.validation.results import QUANTITIES

pytestmark = pytest.mark.engines

_INERTIA = '<inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/>'
_LIMIT = '<limit lower="-1" upper="1" effort="1" velocity="1"/>'


def _arm(inertial: str = "", origin: str = "1 0 0", limit: str = _LIMIT) -> str:
    """Two revolute joints; ``inertial`` goes into both moving links."""
    return f"""<robot name="arm"><link name="base"/>
  <link name="l1">{inertial}</link><link name="l2">{inertial}</link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>
    <axis xyz="0 1 0"/>{limit}</joint>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/>
    <origin xyz="{origin}"/><axis xyz="0 1 0"/>{limit}</joint></robot>"""


MASSIVE = f'<inertial><origin xyz="0.2 0 0"/><mass value="1"/>{_INERTIA}</inertial>'
MASSLESS = (
    '<inertial><mass value="0"/>'
    '<inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial>'
)


def _write(tmp: Path, name: str, text: str) -> Path:
    path = tmp / name
    path.write_text(text)
    return path


def _check(tmp: Path, *args: str) -> tuple[int, dict]:
    out = tmp / "out.json"
    code = main(["check", *args, "--jobs", "1", "--json", str(out)])
    return code, json.loads(out.read_text()) if out.exists() else {}


# ------------------------------------------------------------ engine messages --
def test_mujoco_warnings_become_counted_findings(tmp_path, monkeypatch, capfd) -> None:
    """bravo7_gripper makes MuJoCo warn on every factorisation (massless fingers):
    nothing reaches the terminal, no MUJOCO_LOG.TXT appears, the JSON counts them."""
    monkeypatch.chdir(tmp_path)
    code, doc = _check(tmp_path, "--robot", "bravo7_gripper", "--samples", "3")
    out, err = capfd.readouterr()
    assert "WARNING" not in out + err
    assert not (tmp_path / "MUJOCO_LOG.TXT").exists()
    (r,) = doc["robots"]
    logs = [f["detail"] for f in r["findings"] if f["kind"] == "engine_log"]
    assert logs and all("MuJoCo warned" in d for d in logs)
    assert any("times" in d and "singular" in d for d in logs)


def test_pinocchio_refusal_gives_urdfdoms_reason(tmp_path, capfd) -> None:
    """A <limit> without effort: Pinocchio says only 'not a valid URDF model';
    urdfdom's reason, printed on the native stderr, is captured into the row."""
    path = _write(tmp_path, "noeffort.urdf", _arm(MASSIVE, limit='<limit lower="-1" '
                                                 'upper="1" velocity="1"/>'))
    code, doc = _check(tmp_path, "--urdf", str(path), "--samples", "2")
    out, err = capfd.readouterr()
    (r,) = doc["robots"]
    assert code == 1 and r["status"] == "error"
    assert "limit has no effort" in r["error"]
    assert "urdfdom" not in err and "Error:" not in err + out


# --------------------------------------------------------- vacuous, not compared --
def test_urdf_without_inertials_is_vacuous(tmp_path, capsys) -> None:
    path = _write(tmp_path, "noinertial.urdf", _arm())
    code, doc = _check(tmp_path, "--urdf", str(path), "--samples", "2")
    line = capsys.readouterr().out.splitlines()[0]
    (r,) = doc["robots"]
    assert code == 1
    assert r["status"] == "vacuous" and "zero by construction" in r["error"]
    assert {c["quantity"] for c in r["comparisons"]} == {"jacobian"}
    assert {n["quantity"] for n in r["not_compared"]} >= {"mass_matrix", "gravity"}
    # The summary line never shows a worst error over quantities that were not compared.
    assert "vacuous" in line and f"(1/{len(QUANTITIES)})" in line


def test_all_massless_moving_bodies_is_vacuous(tmp_path) -> None:
    path = _write(tmp_path, "massless.urdf", _arm(MASSLESS))
    code, doc = _check(tmp_path, "--urdf", str(path), "--samples", "2")
    (r,) = doc["robots"]
    assert code == 1 and r["status"] == "vacuous"
    assert not any(c["quantity"] == "forward_dynamics" for c in r["comparisons"])


def test_a_zero_the_structure_gives_is_not_agreement(tmp_path) -> None:
    """Gravity on an arm whose joints are all vertical is zero by structure: every
    engine's round-off on it is "not compared: zero by structure", never agreement (an
    engine whose wrong axis or sign made it nonzero would be compared, and fail:
    tests/validation/test_compare.py). The potential energy, constant but not zero, and
    the rest of the dynamics are compared."""
    vertical = _arm(MASSIVE).replace('axis xyz="0 1 0"', 'axis xyz="0 0 1"')
    path = _write(tmp_path, "vertical.urdf", vertical)
    code, doc = _check(tmp_path, "--urdf", str(path), "--samples", "2")
    (r,) = doc["robots"]
    assert code == 0 and r["status"] == "agree"
    compared = {c["quantity"] for c in r["comparisons"]}
    assert "gravity" not in compared and {"potential_energy", "mass_matrix"} <= compared
    zero = {n["quantity"] for n in r["not_compared"] if n["reason"].startswith("zero by")}
    assert "gravity" in zero and zero <= {"gravity", "gravity_derivatives"}
    assert all(
        n["reason"].startswith("zero by structure: every revolute axis is parallel to gravity")
        for n in r["not_compared"] if n["quantity"] == "gravity"
    )


def test_a_model_spanning_1e300_m_is_refused_not_agreed(tmp_path) -> None:
    path = _write(tmp_path, "far.urdf", _arm(MASSIVE, origin="1e300 0 0"))
    code, doc = _check(tmp_path, "--urdf", str(path), "--samples", "2")
    (r,) = doc["robots"]
    assert code == 1 and r["status"] == "error" and "spans" in r["error"]


def test_memory_guard_names_the_largest_sample_count(tmp_path, monkeypatch) -> None:
    import mtr_dyn.validation as cc

    monkeypatch.setattr(cc.check, "MAX_CHECK_BYTES", 10**6)
    (src,) = cc.standard_sources(["panda"])
    res = cc.check_robot(src, 1000, 0)
    assert res.status == "error" and "use at most" in res.error


# ------------------------------------------------------------ output paths --
@pytest.fixture
def no_run(monkeypatch):
    """Fails the test if a cross-check starts: output paths are checked first."""
    import mtr_dyn.validation as cc

    def boom(*_a, **_k):
        raise AssertionError("the run started before the output path was checked")

    monkeypatch.setattr(cc, "run_checks", boom)


@pytest.mark.parametrize(
    "target",
    ["/proc/mtr_dyn_out.json", "DIR", "/nonexistent_mtr_dyn/dir/a.json", "FILE/a.json"],
)
def test_unwritable_json_is_exit_2_before_the_run(tmp_path, no_run, capsys, target) -> None:
    (tmp_path / "FILE").write_text("x")
    target = target.replace("DIR", str(tmp_path)).replace("FILE", str(tmp_path / "FILE"))
    code = main(["check", "--robot", "ur5", "--json", target])
    err = capsys.readouterr().err
    assert code == 2 and len(err.strip().splitlines()) == 1 and "--json" in err
    assert not Path("/nonexistent_mtr_dyn").exists()


def test_report_out_onto_a_file_or_under_a_missing_folder(tmp_path, no_run, capsys) -> None:
    (tmp_path / "file").write_text("x")
    assert main(["report", "--robot", "ur5", "--out", str(tmp_path / "file")]) == 2
    deep = tmp_path / "a" / "b" / "c"
    assert main(["report", "--robot", "ur5", "--out", str(deep)]) == 2
    assert not (tmp_path / "a").exists()
    assert "--out" in capsys.readouterr().err


def test_json_dash_is_stdout_and_empty_is_refused(tmp_path, monkeypatch, capsys) -> None:
    monkeypatch.chdir(tmp_path)
    assert main(["check", "--robot", "ur5", "--samples", "2", "--jobs", "1", "--json", "-"]) == 0
    captured = capsys.readouterr()
    doc = json.loads(captured.out)
    assert doc["robots"][0]["name"] == "ur5"
    assert "ur5" in captured.err  # the per-robot line moved to stderr
    assert not (tmp_path / "-").exists()
    assert main(["check", "--robot", "ur5", "--json", ""]) == 2


# ------------------------------------------------------------ bad options --
@pytest.mark.parametrize(
    "args",
    [
        ["--seed", "-1"],
        ["--samples", "1000000000"],
        ["--samples", "0"],
        ["--srdf", "x.srdf"],
        ["--floating-base"],
        ["--robot", "Panda"],
    ],
)
def test_bad_options_are_exit_2_with_one_line(args, no_run, capsys) -> None:
    assert main(["check", *args]) == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err and err.strip()


def test_samples_cap_is_stated(capsys) -> None:
    main(["check", "--samples", "1000000000"])
    assert f"{cli.MAX_SAMPLES:,}" in capsys.readouterr().err


def test_unknown_robot_suggests_the_close_name(no_run, capsys) -> None:
    assert main(["check", "--robot", "Panda"]) == 2
    assert "did you mean 'panda'" in capsys.readouterr().err


SRDF_TEMPLATE = """<?xml version="1.0"?>{doctype}
<robot name="arm"><rotor_params>
  <joint name="j1" mass="{mass}" gear_ratio="100"/></rotor_params></robot>"""


@pytest.mark.parametrize(
    "text",
    [
        None,  # the file does not exist
        SRDF_TEMPLATE.format(doctype="", mass="1e-5x"),
        SRDF_TEMPLATE.format(doctype="", mass="-1"),
        SRDF_TEMPLATE.format(doctype="", mass="1e-5")[:-20],  # truncated XML
        SRDF_TEMPLATE.format(
            doctype='<!DOCTYPE r [<!ENTITY e "1e-5">]>', mass="&e;"
        ),
    ],
    ids=["missing", "not-a-number", "negative", "truncated", "entity"],
)
def test_bad_srdf_is_exit_2_naming_the_srdf(tmp_path, no_run, capsys, text) -> None:
    urdf = _write(tmp_path, "arm.urdf", _arm(MASSIVE))
    srdf = tmp_path / "arm.srdf"
    if text is not None:
        srdf.write_text(text)
    assert main(["check", "--urdf", str(urdf), "--srdf", str(srdf)]) == 2
    err = capsys.readouterr().err
    assert "arm.srdf" in err and "Traceback" not in err


def test_repeated_robot_is_checked_once(tmp_path) -> None:
    code, doc = _check(tmp_path, "--robot", "ur5", "--robot", "ur5", "--samples", "2")
    assert [r["name"] for r in doc["robots"]] == ["ur5"]


# ------------------------------------------------------------ small promises --
def test_version_and_help_have_no_markup(capsys) -> None:
    from mtr_dyn import __version__

    with pytest.raises(SystemExit):
        cli.build_parser().parse_args(["--version"])
    assert __version__ in capsys.readouterr().out
    text = cli.build_parser().format_help()
    assert "``" not in text and "check" in text and "vacuous" in text


def test_textbook_files_go_to_a_temporary_folder(tmp_path, monkeypatch) -> None:
    monkeypatch.chdir(tmp_path)
    code, doc = _check(tmp_path, "--textbook", "--robot", "ur5", "--samples", "2")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.json"]
    assert len(doc["robots"]) == 7
    keep = tmp_path / "keep"
    keep.mkdir()
    main(["check", "--textbook", "--robot", "ur5", "--samples", "2", "--work-dir", str(keep)])
    assert (keep / "textbook" / "puma560.urdf").is_file()


def test_robots_header_counts_what_check_checks(capsys, monkeypatch, tmp_path) -> None:
    from mtr_dyn.cli import robots as robot_listing

    monkeypatch.setattr(robot_listing, "engine_view", lambda src: {"mtr_dyn": "1/1"})
    monkeypatch.setattr(robot_listing, "sdf_view", lambda path: "drake=refused: x")
    assert main(["robots"]) == 0
    lines = capsys.readouterr().out.splitlines()
    header, rows = lines[0], lines[1:]
    from mtr_dyn.io.textbook import textbook_arms
    from mtr_dyn.validation.sources import default_sources

    assert sum("SDF only" not in r for r in rows) + len(textbook_arms()) < len(
        default_sources(tmp_path)
    )
    assert f"({len(default_sources(tmp_path))} robots)" in header
    # The SDF-only row's note starts in the column of the others' engine view.
    cassie = next(r for r in rows if r.startswith("cassie"))
    ur5 = next(r for r in rows if r.startswith("ur5 "))
    assert cassie.index("SDF only") == ur5.index("mtr_dyn=")


def test_interrupt_stops_the_pool_every_time(tmp_path) -> None:
    """SIGINT while --jobs 2 runs: exit 130 with the message, promptly, every time.

    Each interrupt comes once the run has printed its first robot (the pool is
    working), then after a growing delay, so that it lands at different moments:
    while workers start, mid-robot, between robots.
    """
    env = {**os.environ, "PYTHONUNBUFFERED": "1"}
    # -X faulthandler: a run still going after the timeout gets SIGABRT, and every
    # thread's stack goes to stderr, so a hang says where it is.
    cmd = [sys.executable, "-X", "faulthandler", "-m", "mtr_dyn", "check", "--jobs", "2",
           "--samples", "200", "--json", str(tmp_path / "never.json")]
    for attempt in range(4):
        proc = subprocess.Popen(
            cmd, cwd=tmp_path, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
            start_new_session=True,
        )
        first = proc.stdout.readline()  # blocks until the first robot is done
        assert first, proc.stderr.read().decode()
        time.sleep(0.4 * attempt)
        os.killpg(proc.pid, signal.SIGINT)  # as a terminal's Ctrl-C: the whole group
        try:
            _, err = proc.communicate(timeout=30)
        except subprocess.TimeoutExpired:
            os.kill(proc.pid, signal.SIGABRT)
            try:
                _, err = proc.communicate(timeout=10)
            except subprocess.TimeoutExpired:
                err = b""
            os.killpg(proc.pid, signal.SIGKILL)
            tail = err.decode(errors="replace")[-4000:]
            pytest.fail(f"attempt {attempt}: still running 30 s after SIGINT; stacks:\n{tail}")
        text = err.decode()
        assert proc.returncode == 130, text
        assert "interrupted; nothing was written" in text and "Traceback" not in text
        assert not (tmp_path / "never.json").exists()


@pytest.mark.timeout(120)
def test_a_10000_link_chain_is_an_error_row_not_a_crash(tmp_path, capsys) -> None:
    """It loads (the tree walk is iterative); the check refuses its size in words."""
    n = 10_000
    inertial = f'<inertial><mass value="1"/>{_INERTIA}</inertial>'
    links = ['<link name="l0"/>'] + [f'<link name="l{i}">{inertial}</link>' for i in range(1, n)]
    joints = [
        f'<joint name="j{i}" type="revolute"><parent link="l{i - 1}"/><child link="l{i}"/>'
        f'<origin xyz="0.001 0 0"/><axis xyz="0 0 1"/>{_LIMIT}</joint>'
        for i in range(1, n)
    ]
    path = _write(tmp_path, "chain.urdf", "<robot name='c'>" + "".join(links + joints) + "</robot>")
    code, doc = _check(tmp_path, "--urdf", str(path), "--samples", "2")
    (r,) = doc["robots"]
    assert code == 1 and r["status"] == "error" and "too large to check" in r["error"]
    assert "Traceback" not in capsys.readouterr().err


def test_default_jobs_follows_the_measured_rule(monkeypatch) -> None:
    monkeypatch.setattr(os, "cpu_count", lambda: 2)
    assert cli.default_jobs(10, 77) == 1
    assert cli.default_jobs(10, 151) == 2
    assert cli.default_jobs(10**5, 1) == 1  # one robot: no pool to fill
    assert cli.build_parser().parse_args(["check"]).jobs is None  # resolved per run


def test_atomic_write_creates_no_folder(tmp_path) -> None:
    from mtr_dyn.atomic import write_text_atomic

    with pytest.raises(FileNotFoundError):
        write_text_atomic(tmp_path / "missing" / "a.json", "{}")
    assert not (tmp_path / "missing").exists()


def test_references_verify_counts_engine_output_instead_of_printing_it(
    monkeypatch, capfd
) -> None:
    """An engine that writes on the native stderr while references are recomputed."""
    import mtr_dyn.engines as engines
    from mtr_dyn.cli.commands import main as cli_main

    real = engines.load_pinocchio

    def noisy(*args, **kwargs):
        os.write(2, b"native noise from an engine\n")
        return real(*args, **kwargs)

    monkeypatch.setattr(engines, "load_pinocchio", noisy)
    refs = ROOT / "references"
    assert cli_main(["references", "verify", "--dir", str(refs), "--robot", "ur5"]) == 0
    out, err = capfd.readouterr()
    assert "native noise" not in err
    assert "an engine printed 1x: native noise from an engine" in out


def test_as_loaded_without_a_urdf_is_bad_input(no_run, capsys) -> None:
    """cassie ships only an SDF: --as-loaded cassie must not fall back to the default set."""
    assert main(["check", "--as-loaded", "cassie"]) == 2
    assert "cassie" in capsys.readouterr().err
