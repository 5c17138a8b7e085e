"""``mtr_dyn.cli.precommit``: the pre-commit hook's command line for ``mtr-dyn check``
(``--urdf`` before each file pre-commit appends) and the files it names as failing."""

from __future__ import annotations

from pathlib import Path

import pytest
from helpers.report_docs import all_agree, document, robot

from mtr_dyn.cli import precommit
from mtr_dyn.cli.precommit import HOOK_SAMPLES, check_argv, failing_files


def _argv(*args: str) -> list[str]:
    return check_argv(precommit._parser().parse_args(list(args)), "/tmp/r.json")


def test_each_file_gets_urdf_and_the_hook_defaults() -> None:
    assert _argv("a.urdf", "b/c.urdf") == [
        "check", "--urdf", "a.urdf", "--urdf", "b/c.urdf",
        "--samples", str(HOOK_SAMPLES), "--json", "/tmp/r.json", "--fix-inertias",
    ]


def test_options_are_passed_on() -> None:
    argv = _argv("a.urdf", "--samples", "7", "--engines", "pinocchio", "--format", "junit",
                 "--floating-base", "--fix-inertias")
    assert argv[argv.index("--samples") + 1] == "7"
    assert argv[-6:] == ["--fix-inertias", "--engines", "pinocchio", "--format", "junit",
                         "--floating-base"]


def test_failing_files_are_named_as_given(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    (tmp_path / "arms").mkdir()
    ok, bad, err = (tmp_path / "arms" / n for n in ("ok.urdf", "bad.urdf", "err.urdf"))
    doc = document([
        {**all_agree("ok"), "urdf_path": str(ok)},
        robot("bad", "disagree", [], urdf_path=str(bad)),
        robot("err", "error", [], urdf_path=str(err), error="MuJoCo:\n  refused"),
        robot("gone", "error", [], urdf_path=None),
    ])
    given = ["arms/ok.urdf", "arms/bad.urdf", "arms/../arms/err.urdf"]
    assert failing_files(doc, given) == [
        "arms/bad.urdf: disagree",
        "arms/../arms/err.urdf: error (MuJoCo: refused)",
        "gone: error",
    ]


def test_no_file_is_no_run() -> None:
    assert precommit.main([]) == 0
