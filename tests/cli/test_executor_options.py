"""``mtr_dyn.cli.executor_options``: --executor and --scheduler, and the combinations
that cannot run refused through the parser (exit status 2, one line)."""

from __future__ import annotations

import argparse
import importlib.util

import pytest

from mtr_dyn.cli.executor_options import (
    EXECUTORS,
    add_executor_options,
    check_executor_options,
)


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="mtr-dyn check")
    p.add_argument("--jobs", type=int)
    add_executor_options(p)
    return p


def _check(argv: list[str]) -> argparse.Namespace:
    p = _parser()
    args = p.parse_args(argv)
    check_executor_options(p, args)
    return args


def _refused(argv: list[str], capsys: pytest.CaptureFixture[str]) -> str:
    with pytest.raises(SystemExit) as info:
        _check(argv)
    assert info.value.code == 2
    return capsys.readouterr().err


def test_the_default_is_local_without_a_scheduler() -> None:
    args = _check([])
    assert (args.executor, args.scheduler) == ("local", None)
    assert _check(["--jobs", "3"]).jobs == 3


def test_the_choices_are_the_executors(capsys: pytest.CaptureFixture[str]) -> None:
    assert set(EXECUTORS) == {"local", "dask"}
    assert "invalid choice" in _refused(["--executor", "ray"], capsys)


def test_a_scheduler_without_dask_is_refused(capsys: pytest.CaptureFixture[str]) -> None:
    err = _refused(["--scheduler", "tcp://h:8786"], capsys)
    assert "--scheduler tcp://h:8786 applies to --executor dask" in err


def test_dask_needs_a_scheduler(capsys: pytest.CaptureFixture[str]) -> None:
    assert "needs --scheduler ADDRESS" in _refused(["--executor", "dask"], capsys)


def test_dask_with_jobs_is_refused(capsys: pytest.CaptureFixture[str]) -> None:
    argv = ["--executor", "dask", "--scheduler", "tcp://h:8786", "--jobs", "2"]
    assert "--jobs sets this machine's worker processes" in _refused(argv, capsys)


@pytest.mark.skipif(importlib.util.find_spec("distributed") is None, reason="needs dask")
def test_dask_with_a_scheduler_is_accepted() -> None:
    args = _check(["--executor", "dask", "--scheduler", "tcp://h:8786"])
    assert (args.executor, args.scheduler) == ("dask", "tcp://h:8786")
