"""``mtr_dyn.cli.precommit``: the pre-commit hook's command line for ``mtr-dyn check``
(``--urdf`` before each file pre-commit appends) and the files it names as failing."""

from __future__ import annotations

from pathlib import Path

import pytest
from helpers.invalid_models import TRIANGLE_URDF
from helpers.report_docs import all_agree, document, invalid_robot, robot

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


def test_fail_on_is_checked_and_passed_on() -> None:
    argv = _argv("a.urdf", "--fail-on", "disagree,warning")
    assert argv[-2:] == ["--fail-on", "disagree,warning"]
    with pytest.raises(SystemExit):
        _argv("a.urdf", "--fail-on", "agree")


def test_failing_files_follow_fail_on() -> None:
    bad = invalid_robot("rod", "rod.urdf", 7)
    assert failing_files(document([bad]), ["rod.urdf"]) == [
        "rod.urdf: invalid (invalid model: inertia_triangle_inequality on 'rod'; the "
        "comparisons: agree)"
    ]
    assert failing_files(document([bad]), ["rod.urdf"], {"disagree"}) == []
    warned = {**all_agree("arm"), "urdf_path": "arm.urdf", "findings": [
        {"kind": "missing_limit", "body": "l", "detail": "d", "severity": "warning",
         "file": "arm.urdf", "line": 3}]}
    assert failing_files(document([warned]), ["arm.urdf"]) == []
    assert failing_files(document([warned]), ["arm.urdf"], {"warning"}) == [
        "arm.urdf: agree (warnings: missing_limit)"
    ]




@pytest.mark.engines
def test_the_hook_and_the_check_fail_an_invalid_model_alike(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from mtr_dyn.cli.commands import main as check_main

    path = tmp_path / "bad_rod.urdf"
    path.write_text(TRIANGLE_URDF)
    engines = ["--engines", "pinocchio,mujoco"]
    for fail_on, expected in ((None, 1), ("disagree,error,vacuous", 0)):
        option = [] if fail_on is None else ["--fail-on", fail_on]
        hook = precommit.main([str(path), *engines, *option])
        err = capsys.readouterr().err
        check = check_main(["check", str(path), "--samples", str(HOOK_SAMPLES), *engines,
                            *option])
        capsys.readouterr()
        assert hook == check == expected
        said = f"mtr-dyn-check: {path}: invalid (invalid model: inertia_triangle_inequality"
        assert (said in err) == (expected == 1)


def test_no_file_is_no_run() -> None:
    assert precommit.main([]) == 0
