"""``mtr_dyn.atomic``: one file replaced whole, and several files replaced together.

Interrupted writes (a kill mid-run) are tested on whole processes in
tests/test_safe_outputs.py; here the contract of each function on its own.
"""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from mtr_dyn.atomic import (
    CURRENT,
    RUN_PREFIX,
    write_bytes_atomic,
    write_files_together,
    write_text_atomic,
)


def test_write_bytes_replaces_the_file_and_leaves_nothing_else(tmp_path: Path) -> None:
    target = tmp_path / "out.json"
    target.write_bytes(b"old")
    write_bytes_atomic(target, b"\x00new\xff")
    assert target.read_bytes() == b"\x00new\xff"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.json"]


def test_write_text_is_utf8(tmp_path: Path) -> None:
    target = tmp_path / "t.txt"
    write_text_atomic(target, "q̈ = D⁻¹ τ")
    assert target.read_bytes() == "q̈ = D⁻¹ τ".encode()


def test_the_mode_is_that_of_a_plain_open(tmp_path: Path) -> None:
    """mkstemp creates 0600; the result must have the mode open() would give."""
    plain = tmp_path / "plain"
    plain.write_bytes(b"")
    ours = tmp_path / "ours"
    write_bytes_atomic(ours, b"x")
    assert ours.stat().st_mode & 0o777 == plain.stat().st_mode & 0o777


def test_a_missing_folder_is_not_created(tmp_path: Path) -> None:
    with pytest.raises(FileNotFoundError):
        write_bytes_atomic(tmp_path / "no" / "such" / "file", b"x")
    assert list(tmp_path.iterdir()) == []


def test_a_failed_write_keeps_the_old_file_and_no_temporary(tmp_path: Path) -> None:
    target = tmp_path / "keep.txt"
    target.write_text("old")

    with pytest.raises(TypeError):
        write_bytes_atomic(target, "not bytes")  # type: ignore[arg-type]
    assert target.read_text() == "old"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["keep.txt"]


def test_files_together_are_links_through_one_run_folder(tmp_path: Path) -> None:
    out = tmp_path / "report"
    paths = write_files_together(out, {"index.html": b"<p>1</p>", "results.json": b"{}"})
    assert paths == {"index.html": out / "index.html", "results.json": out / "results.json"}
    assert (out / "index.html").read_bytes() == b"<p>1</p>"
    assert (out / "results.json").read_bytes() == b"{}"
    runs = [p.name for p in out.iterdir() if p.name.startswith(RUN_PREFIX)]
    assert len(runs) == 1
    assert os.readlink(out / CURRENT) == runs[0]
    for name in ("index.html", "results.json"):
        assert (out / name).is_symlink()
        assert (out / name).resolve() == (out / runs[0] / name).resolve()


def test_a_second_run_replaces_all_files_and_removes_the_old_run(tmp_path: Path) -> None:
    out = tmp_path / "report"
    out.mkdir()
    (out / "keep.txt").write_text("not ours")
    write_files_together(out, {"a": b"1", "b": b"1"})
    write_files_together(out, {"a": b"2", "b": b"2"})
    assert (out / "a").read_bytes() == (out / "b").read_bytes() == b"2"
    assert len([p for p in out.iterdir() if p.name.startswith(RUN_PREFIX)]) == 1
    assert (out / "keep.txt").read_text() == "not ours"


def test_a_plain_file_of_the_same_name_is_taken_over(tmp_path: Path) -> None:
    out = tmp_path / "report"
    out.mkdir()
    (out / "index.html").write_bytes(b"plain")
    write_files_together(out, {"index.html": b"new"})
    assert (out / "index.html").is_symlink()
    assert (out / "index.html").read_bytes() == b"new"


@pytest.mark.parametrize("name", ["", "a/b", ".hidden", CURRENT])
def test_names_that_are_not_plain_file_names_are_refused(tmp_path: Path, name: str) -> None:
    with pytest.raises(ValueError, match="not a plain file name"):
        write_files_together(tmp_path / "out", {name: b"x"})
    assert not (tmp_path / "out").exists()


def test_only_the_leaf_folder_is_created(tmp_path: Path) -> None:
    with pytest.raises(FileNotFoundError):
        write_files_together(tmp_path / "missing" / "out", {"a": b"x"})
    assert not (tmp_path / "missing").exists()
