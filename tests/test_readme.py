"""Every code block of the README runs as written (issue 10: the first snippet failed).

Python blocks run in a fresh interpreter; shell blocks run line by line with
``mtr-dyn`` from this environment, in a temporary folder that holds the files the
README names (``my.urdf``: a copy of a standard robot's URDF; ``references``: the
checkout's folder). ``make`` lines are the two entry points that CI itself runs, so
they are not run again here.
"""

from __future__ import annotations

import os
import re
import shlex
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from helpers.paths import ROOT

README = ROOT / "README.md"
BLOCK = re.compile(r"^```(\w+)\n(.*?)^```", re.S | re.M)
#: Commands whose documented exit status is 1 on the standard set: one robot of
#: example-robot-data (alex_psyonic_hands) cannot be loaded (a mimic names a missing joint).
MAY_EXIT_1 = ("mtr-dyn check", "mtr-dyn report --strict")

pytestmark = [pytest.mark.engines, pytest.mark.slow]


def _blocks(lang: str) -> list[str]:
    return [body for kind, body in BLOCK.findall(README.read_text()) if kind == lang]


def test_readme_has_the_blocks_this_test_runs() -> None:
    assert _blocks("python") and _blocks("sh")
    assert {kind for kind, _ in BLOCK.findall(README.read_text())} <= {
        "python", "sh", "text", "yaml"
    }


def test_ci_section_is_the_checked_one() -> None:
    """The README's "Use it in your CI" is examples/ci/README_SECTION.md, whose workflow
    and pre-commit snippets tests/cli/test_ci_examples.py validates."""
    section = (ROOT / "examples" / "ci" / "README_SECTION.md").read_text(encoding="utf-8")
    assert section.strip() in README.read_text()


def test_layout_tree_names_every_folder_of_the_package() -> None:
    """The README's layout is the package's tree: one line per folder, none missing,
    none that is not there."""
    text = README.read_text(encoding="utf-8")
    section = text[text.index("## Layout") :]
    tree = next(body for kind, body in BLOCK.findall(section) if kind == "text")
    named = set(re.findall(r"[─ ]([a-z_]+)/ ", tree))
    package = ROOT / "mtr_dyn"
    folders = {
        p.name
        for p in package.rglob("*")
        if p.is_dir() and (p / "__init__.py").exists() and p != package
    }
    assert named == folders


@pytest.fixture
def workdir(tmp_path: Path) -> Path:
    from mtr_dyn.io.registry import robot_record

    shutil.copy(robot_record("ur5").urdf_path, tmp_path / "my.urdf")
    (tmp_path / "references").symlink_to(ROOT / "references")
    return tmp_path


@pytest.mark.parametrize("index", range(len(_blocks("python"))))
def test_python_block_runs(index: int, workdir: Path) -> None:
    code = _blocks("python")[index]
    proc = subprocess.run(
        [sys.executable, "-c", code], cwd=workdir, capture_output=True, text=True, timeout=600
    )
    assert proc.returncode == 0, proc.stderr[-3000:]


def _shell_lines() -> list[str]:
    lines = []
    for body in _blocks("sh"):
        for raw in body.splitlines():
            line = raw.split(" #", 1)[0].strip()
            if line and not line.startswith("make "):
                lines.append(line)
    return lines


@pytest.mark.parametrize("line", _shell_lines())
def test_shell_line_runs(line: str, workdir: Path) -> None:
    argv = shlex.split(line)
    assert argv[0] == "mtr-dyn", f"README shell line is not an mtr-dyn command: {line}"
    exe = Path(sys.executable).with_name("mtr-dyn")
    env = {k: v for k, v in os.environ.items() if k != "CI"}
    proc = subprocess.run(
        [str(exe), *argv[1:]], cwd=workdir, capture_output=True, text=True, timeout=900, env=env
    )
    allowed = {0, 1} if line.startswith(MAY_EXIT_1) else {0}
    assert proc.returncode in allowed, (proc.stdout[-2000:], proc.stderr[-2000:])
    assert "Traceback" not in proc.stderr
