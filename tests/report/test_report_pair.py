"""The report's two files are replaced together (issue 10, item 10).

``write_report`` must leave ``index.html`` and ``results.json`` from the same run
whatever instant the process dies at: checked by SIGKILL before each system call that
changes the folder (a subprocess), by an exception at each ``os.replace``/``os.symlink``
(in-process, the whole ``write_report``), and by a name with a non-UTF-8 byte (both
files written, with the byte as a backslash escape) or a document that cannot be
encoded (neither written). A later run removes what a killed run left behind.
"""

from __future__ import annotations

import json
import os
import re
import signal
import subprocess
import sys
from pathlib import Path

import pytest
from helpers.report_docs import all_agree, document

import mtr_dyn.atomic as atomic
from mtr_dyn.report import write_report

ATOMIC_PY = Path(atomic.__file__)
USER_FILE = "notes.txt"
#: System calls (os functions) before each of which the child kills itself.
KILL_POINTS = ("open", "write", "fsync", "close", "replace", "symlink", "mkdir", "chmod",
               "unlink", "rmdir", "scandir")
#: Generous bound on the number of such calls one write makes (the loop must end).
MAX_CALLS = 400

CHILD = r"""
import importlib.util, os, signal, sys
spec = importlib.util.spec_from_file_location("atomic_under_test", sys.argv[1])
atomic = importlib.util.module_from_spec(spec); spec.loader.exec_module(atomic)
kill_at, folder, tag = int(sys.argv[2]), sys.argv[3], sys.argv[4]
count = 0
def wrap(fn):
    def wrapper(*args, **kwargs):
        global count
        count += 1
        if count == kill_at:
            os.kill(os.getpid(), signal.SIGKILL)
        return fn(*args, **kwargs)
    return wrapper
for name in sys.argv[5].split(","):
    setattr(os, name, wrap(getattr(os, name)))
atomic.write_files_together(folder, {"index.html": f"<p>{tag}</p>".encode(),
                                     "results.json": f'{{"run": "{tag}"}}'.encode()})
"""


def _pair(folder: Path) -> tuple[str | None, str | None]:
    """The run tag each public file shows (None: the file is absent)."""
    html = folder / "index.html"
    js = folder / "results.json"
    h = re.fullmatch(r"<p>(\w+)</p>", html.read_text()).group(1) if html.exists() else None
    j = json.loads(js.read_text())["run"] if js.exists() else None
    return h, j


def _write(folder: Path, tag: str) -> None:
    atomic.write_files_together(folder, {"index.html": f"<p>{tag}</p>".encode(),
                                         "results.json": f'{{"run": "{tag}"}}'.encode()})


def _prepare(folder: Path, before: str) -> None:
    folder.mkdir()
    (folder / USER_FILE).write_text("the user's")
    if before == "committed":
        _write(folder, "old")
    elif before == "plain":  # a report written by an older mtr_dyn: two plain files
        (folder / "index.html").write_text("<p>old</p>")
        (folder / "results.json").write_text('{"run": "old"}')


@pytest.mark.timeout(300)
@pytest.mark.parametrize("before", ["committed", "plain", "empty"])
def test_sigkill_at_every_step_leaves_a_pair_from_one_run(tmp_path, before):
    expected_old = (None, None) if before == "empty" else ("old", "old")
    finished = False
    for kill_at in range(1, MAX_CALLS):
        folder = tmp_path / f"k{kill_at}"
        _prepare(folder, before)
        run = subprocess.run(
            [sys.executable, "-c", CHILD, str(ATOMIC_PY), str(kill_at), str(folder), "new",
             ",".join(KILL_POINTS)], capture_output=True, text=True, timeout=60)
        pair = _pair(folder)
        assert pair in (expected_old, ("new", "new")), (kill_at, pair, run.stderr)
        if run.returncode == 0:
            assert pair == ("new", "new")
            finished = True
        else:
            assert run.returncode == -signal.SIGKILL, run.stderr
        # The next run cleans up: only the report's names and the user's file remain.
        _write(folder, "next")
        assert _pair(folder) == ("next", "next")
        names = sorted(p.name for p in folder.iterdir())
        runs = [n for n in names if n.startswith(atomic.RUN_PREFIX)]
        assert len(runs) == 1 and sorted(set(names) - set(runs)) == [
            atomic.CURRENT, "index.html", "notes.txt", "results.json"], (kill_at, names)
        assert (folder / USER_FILE).read_text() == "the user's"
        if finished:
            break
    assert finished, f"the write did not finish within {MAX_CALLS} system calls"
    assert kill_at > 10, "too few kill points: the patching did not take"


def _run_id(folder: Path) -> tuple[str | None, str | None]:
    html = folder / "index.html"
    js = folder / "results.json"
    h = None
    if html.exists():
        m = re.search(r'<meta name="mtr-dyn-run" content="(\w+)">', html.read_text("utf-8"))
        h = m.group(1) if m else "no id"
    j = json.loads(js.read_text("utf-8")).get("run_id", "no id") if js.exists() else None
    return h, j


@pytest.mark.parametrize("fn", ["replace", "symlink", "fsync"])
def test_write_report_interrupted_at_each_call_keeps_one_run(tmp_path, monkeypatch, fn):
    """An exception (Ctrl-C) at the k-th call of ``fn`` inside ``write_report``: the
    pair shown is from one run (the previous one, or the new one once committed); no
    run folder but the current one is left behind."""
    out = tmp_path / "site"
    doc = document([all_agree("a")])
    write_report(doc, out)
    old = _run_id(out)
    assert old[0] == old[1] and old[0] not in (None, "no id")
    real = getattr(os, fn)
    seen = set()
    for k in range(1, 40):
        calls = {"n": 0}

        def interrupt(*args, _k=k, calls=calls, **kwargs):
            calls["n"] += 1
            if calls["n"] == _k:
                raise KeyboardInterrupt
            return real(*args, **kwargs)

        monkeypatch.setattr(os, fn, interrupt)
        try:
            write_report(doc, out)
            done = True
        except KeyboardInterrupt:
            done = False
        finally:
            monkeypatch.setattr(os, fn, real)
        now = _run_id(out)
        # Interrupted before the commit: the previous run; after it (the folder's
        # fsync that follows the switch): the new one. Never a mix.
        assert now[0] == now[1] and now[0] not in (None, "no id"), (k, now)
        seen.add(now[0])
        hidden = [p.name for p in out.iterdir() if p.name.startswith(".")]
        assert len([h for h in hidden if h.startswith(atomic.RUN_PREFIX)]) == 1, (k, hidden)
        if done:
            assert old[0] in seen or fn == "fsync", "no interruption kept the old run"
            return
    pytest.fail(f"write_report called os.{fn} more than 40 times")


def test_non_utf8_file_name_writes_both_files(tmp_path):
    name = os.fsdecode(b"/tmp/ro\xffbot.urdf")
    assert "\udcff" in name
    r = all_agree(os.fsdecode(b"ro\xffbot"))
    r["urdf_path"] = name
    r["error"] = f"cannot read {name}"
    out = tmp_path / "site"
    write_report(document([r]), out)
    page = (out / "index.html").read_text("utf-8")
    data = json.loads((out / "results.json").read_text("utf-8"))
    assert "ro\\xffbot" in page and "/tmp/ro\\xffbot.urdf" in page
    assert data["robots"][0]["name"] == "ro\\xffbot"
    assert data["robots"][0]["urdf_path"] == "/tmp/ro\\xffbot.urdf"
    ids = _run_id(out)
    assert ids[0] == ids[1] and ids[0] not in (None, "no id")


def test_unencodable_document_writes_neither(tmp_path):
    """A NaN (refused by strict JSON) fails before anything is written: the old pair
    stays and no run folder is left."""
    out = tmp_path / "site"
    write_report(document([all_agree("a")]), out)
    old = _run_id(out)
    bad = all_agree("b")
    bad["seconds"] = float("nan")
    with pytest.raises(ValueError):
        write_report(document([bad]), out)
    assert _run_id(out) == old
    assert len([p for p in out.iterdir() if p.name.startswith(atomic.RUN_PREFIX)]) == 1


def test_only_the_leaf_folder_is_created(tmp_path):
    with pytest.raises(FileNotFoundError):
        write_report(document([all_agree("a")]), tmp_path / "missing" / "site")
    assert not (tmp_path / "missing").exists()
