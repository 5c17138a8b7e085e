"""validation/tasks.py: the order the pool starts tasks in, and a worker that turns a
crash into an "error" row instead of losing the run."""

from __future__ import annotations

import dataclasses

from mtr_dyn.validation import tasks
from mtr_dyn.validation.implementations import DEFAULT
from mtr_dyn.validation.sources import AS_LOADED, RobotSource, textbook_sources


def _task(src: RobotSource):
    return (src, 2, 0, True, ("pinocchio",), 1, DEFAULT)


def test_as_loaded_rows_start_first_and_the_rest_keep_their_order(tmp_path) -> None:
    base = textbook_sources(tmp_path)[0]
    kinds = ["urdf", AS_LOADED, "urdf", AS_LOADED, "mjcf"]
    order = tasks.start_order([_task(dataclasses.replace(base, name=f"r{i}", source=k))
                               for i, k in enumerate(kinds)])
    assert order == [1, 3, 0, 2, 4]


def test_the_worker_passes_the_task_on_and_returns_json(monkeypatch, tmp_path) -> None:
    src = textbook_sources(tmp_path)[0]
    seen = {}

    class Row:
        def to_json(self):
            return {"name": "ok"}

    def fake_check(*args, **kwargs):
        seen["args"], seen["kwargs"] = args, kwargs
        return Row()

    monkeypatch.setattr(tasks, "check_robot", fake_check)
    assert tasks.check_worker(_task(src)) == {"name": "ok"}
    assert seen["args"] == (src, 2, 0, True, ("pinocchio",), 1)
    assert seen["kwargs"] == {"implementations": DEFAULT}


def test_a_crashing_robot_gives_an_error_row(monkeypatch, tmp_path) -> None:
    src = textbook_sources(tmp_path)[0]

    def boom(*args, **kwargs):
        raise RuntimeError("boom")

    monkeypatch.setattr(tasks, "check_robot", boom)
    row = tasks.check_worker(_task(src))
    assert (row["name"], row["source"], row["status"]) == (src.name, src.source, "error")
    assert row["error"] == "internal error: RuntimeError: boom"
