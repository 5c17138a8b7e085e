"""Safe outputs: interrupted writes leave the old file, --out deletes nothing, no mesh is opened.

* Every file is written to a temporary file in the same folder and renamed
  (mtr_dyn.atomic): interrupting a write after the temporary file is complete, or
  a whole ``mtr-dyn check --json`` process with SIGINT, leaves the previous file
  byte for byte and no temporary file behind.
* ``mtr-dyn report --out DIR`` writes index.html and results.json (links through the
  hidden ``.mtr_dyn-current`` to one ``.mtr_dyn-run-*`` folder, see
  ``mtr_dyn.atomic.write_files_together``) and touches nothing else in DIR.
* Paths in URDF text (``<mesh filename>``, ``package://``, ``file://``) are never
  opened, stat-ed or followed: by our reader (open/stat recorded in-process) and by
  the whole cross-check including both engines (system calls traced with strace).
"""

from __future__ import annotations

import builtins
import io
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

import mtr_dyn
from mtr_dyn import atomic
from mtr_dyn.cli import commands as cli

PREVIOUS = b'{"previous": "complete file"}\n'
GOOD_URDF = """<?xml version="1.0"?>
<robot name="meshy">
  <link name="base">
    <visual><geometry><mesh filename="{abs_mesh}"/></geometry></visual>
  </link>
  <link name="arm">
    <inertial><origin xyz="0 0 0.1"/><mass value="1"/>
      <inertia ixx="0.1" iyy="0.1" izz="0.05" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><geometry><mesh filename="package://sentinel_pkg/meshes/arm_sentinel.stl"/>
    </geometry></visual>
    <collision><geometry><mesh filename="file:///etc/passwd" scale="1 1 1"/></geometry>
    </collision>
    <collision><geometry><mesh filename="../sentinel_relative/arm_sentinel.dae"/>
    </geometry></collision>
  </link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="arm"/>
    <axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
</robot>
"""
#: Every mesh path of GOOD_URDF holds one of these. (Not plain "sentinel": Drake stats
#: its own resource marker, pydrake/share/drake/.drake-find_resource-sentinel.)
SENTINELS = ("sentinel_abs", "sentinel_pkg", "sentinel_relative", "arm_sentinel", "/etc/passwd")


def _leftovers(folder: Path, keep: set[str]) -> list[str]:
    return sorted(p.name for p in folder.iterdir() if p.name not in keep)


# ------------------------------------------------------------------ atomic writes --
@pytest.mark.parametrize("where", ["fsync", "replace"])
def test_interrupted_write_keeps_previous_file(tmp_path, monkeypatch, where):
    target = tmp_path / "out.json"
    target.write_bytes(PREVIOUS)
    seen = []

    def interrupt(*args):
        # The temporary file is complete (fsync: written and flushed; replace: closed).
        seen.extend(p.name for p in tmp_path.iterdir() if p.name.endswith(".tmp"))
        raise KeyboardInterrupt

    monkeypatch.setattr(atomic.os, where, interrupt)
    with pytest.raises(KeyboardInterrupt):
        atomic.write_bytes_atomic(target, b"new contents " * 1000)
    assert seen, "the temporary file was not in the target's folder"
    assert target.read_bytes() == PREVIOUS
    assert _leftovers(tmp_path, {"out.json"}) == []


@pytest.mark.engines
def test_cli_interrupted_while_writing_json(tmp_path, monkeypatch, capsys):
    target = tmp_path / "out.json"
    target.write_bytes(PREVIOUS)

    def interrupt(*args):
        raise KeyboardInterrupt

    monkeypatch.setattr(atomic.os, "replace", interrupt)
    code = cli.main(["check", "--robot", "ur5", "--samples", "2", "--jobs", "1",
                     "--json", str(target)])
    err = capsys.readouterr().err
    assert code == 130 and "interrupted" in err and "Traceback" not in err
    assert target.read_bytes() == PREVIOUS
    assert _leftovers(tmp_path, {"out.json"}) == []


@pytest.mark.engines
def test_sigint_to_a_running_check(tmp_path):
    """A real Ctrl-C: SIGINT to ``mtr-dyn check --json`` while it works."""
    target = tmp_path / "out.json"
    target.write_bytes(PREVIOUS)
    # Enough work (about a minute) that the signal always lands mid-run.
    cmd = [sys.executable, "-m", "mtr_dyn", "check", "--robot", "talos", "--robot",
           "panda", "--samples", "50000", "--jobs", "1", "--json", str(target)]
    proc = subprocess.Popen(cmd, cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    time.sleep(2.0)  # imports done, the check is running
    proc.send_signal(signal.SIGINT)
    try:
        _, err = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode in (130, -signal.SIGINT), err.decode()
    assert target.read_bytes() == PREVIOUS
    assert _leftovers(tmp_path, {"out.json", "reports"}) == []


# ------------------------------------------------------------------------ --out --
@pytest.mark.engines
def test_report_out_touches_only_its_own_files(tmp_path, monkeypatch, capsys):
    pytest.importorskip("mtr_dyn.report")
    out = tmp_path / "site"
    out.mkdir()
    (out / "notes.txt").write_text("mine, not the report's")
    (out / "old.html").write_text("an older page")
    (out / "sub").mkdir()
    (out / "sub" / "keep.json").write_text("{}")
    before = {p: p.read_bytes() for p in out.rglob("*") if p.is_file()}
    monkeypatch.chdir(tmp_path)
    code = cli.main(["report", "--robot", "ur5", "--samples", "2", "--jobs", "1",
                     "--out", str(out)])
    assert code == cli.EXIT_OK, capsys.readouterr().err
    after = {p for p in out.rglob("*") if p.is_file()}
    for p, data in before.items():
        assert p.read_bytes() == data
    # New entries: the two public names and the report's hidden run folder and link.
    new = {p.relative_to(out).parts[0] for p in after - set(before)}
    new |= {p.name for p in out.iterdir()} - {p.relative_to(out).parts[0] for p in before}
    from mtr_dyn.atomic import CURRENT, RUN_PREFIX

    runs = {n for n in new if n.startswith(RUN_PREFIX)}
    assert len(runs) == 1 and new - runs == {"index.html", "results.json", CURRENT}, new


# ---------------------------------------------------------- no paths followed --
def test_reader_opens_only_the_urdf(tmp_path, monkeypatch):
    path = tmp_path / "meshy.urdf"
    path.write_text(GOOD_URDF.format(abs_mesh=tmp_path / "sentinel_abs.stl"))
    mtr_dyn.robot_from_urdf_text(path.read_text())  # warm the imports (defusedxml)
    touched: list[str] = []

    def spy(fn):
        def wrapper(target, *args, **kwargs):
            if isinstance(target, (str, bytes, os.PathLike)):
                touched.append(os.fsdecode(target))
            return fn(target, *args, **kwargs)

        return wrapper

    for mod, name in ((builtins, "open"), (io, "open"), (os, "open"), (os, "stat"),
                      (os, "lstat"), (os, "listdir"), (os, "scandir"), (os, "readlink")):
        monkeypatch.setattr(mod, name, spy(getattr(mod, name)))
    try:
        robot = mtr_dyn.load_urdf(path)
    finally:
        monkeypatch.undo()
    assert robot.joint_names == ("j1",)
    assert touched and set(touched) == {str(path)}, touched


def _strace_works(tmp_path: Path) -> bool:
    if shutil.which("strace") is None:
        return False
    probe = subprocess.run(["strace", "-f", "-o", str(tmp_path / "probe.log"), "true"],
                           capture_output=True)
    return probe.returncode == 0


@pytest.mark.engines
def test_cross_check_with_engines_never_touches_mesh_paths(tmp_path):
    """Our reader, Pinocchio and MuJoCo on a URDF full of mesh paths: no system call
    names any of them (absolute, package://, file://, relative)."""
    if not _strace_works(tmp_path):
        pytest.skip("strace is not available or not permitted here")
    path = tmp_path / "meshy.urdf"
    path.write_text(GOOD_URDF.format(abs_mesh=tmp_path / "sentinel_abs.stl"))
    log = tmp_path / "trace.log"
    cmd = ["strace", "-f", "-qq", "-e", "trace=file", "-o", str(log), sys.executable, "-m",
           "mtr_dyn", "check", "--urdf", str(path), "--samples", "2", "--jobs", "1",
           "--work-dir", str(tmp_path / "work")]
    run = subprocess.run(cmd, cwd=tmp_path, capture_output=True, timeout=300)
    assert run.returncode in (cli.EXIT_OK, cli.EXIT_DISAGREE), run.stderr.decode()[-2000:]
    trace = log.read_text(errors="replace")
    assert str(path) in trace  # the trace does see file access
    offending = [line for line in trace.splitlines() if any(s in line for s in SENTINELS)]
    assert offending == []
