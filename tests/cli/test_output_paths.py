"""``mtr_dyn.cli.output_paths``: an output path that cannot be written is refused
before the run, with one line naming the path, and nothing is left behind."""

from __future__ import annotations

from pathlib import Path

import pytest

from mtr_dyn.cli.output_paths import OutputPathError, check_output_file, check_output_folder
from mtr_dyn.errors import MtrDynError


def test_a_writable_file_path_is_returned_and_nothing_is_created(tmp_path: Path) -> None:
    path = str(tmp_path / "results.json")
    assert check_output_file(path) == Path(path)
    assert list(tmp_path.iterdir()) == []


def test_an_existing_file_may_be_overwritten(tmp_path: Path) -> None:
    path = tmp_path / "results.json"
    path.write_text("old")
    assert check_output_file(str(path)) == path
    assert path.read_text() == "old"


def test_an_empty_file_path_is_refused() -> None:
    with pytest.raises(OutputPathError, match="--json: empty path"):
        check_output_file("")


def test_a_folder_is_not_a_file(tmp_path: Path) -> None:
    with pytest.raises(OutputPathError, match="is a folder"):
        check_output_file(str(tmp_path), what="--junit")


def test_a_missing_folder_of_a_file_is_not_created(tmp_path: Path) -> None:
    path = str(tmp_path / "no" / "results.json")
    with pytest.raises(OutputPathError) as info:
        check_output_file(path)
    assert path in str(info.value) and "does not exist" in str(info.value)
    assert not (tmp_path / "no").exists()


def test_a_file_in_place_of_the_folder_is_named(tmp_path: Path) -> None:
    (tmp_path / "f").write_text("")
    with pytest.raises(OutputPathError, match="is not a folder"):
        check_output_file(str(tmp_path / "f" / "results.json"))


def test_an_output_folder_may_exist_or_be_created_later(tmp_path: Path) -> None:
    assert check_output_folder(str(tmp_path)) == tmp_path
    leaf = tmp_path / "report"
    assert check_output_folder(str(leaf)) == leaf
    assert not leaf.exists()  # only the writer creates it
    assert list(tmp_path.iterdir()) == []  # the probe is gone


def test_an_output_folder_needs_its_parent(tmp_path: Path) -> None:
    with pytest.raises(OutputPathError, match="only the leaf is created"):
        check_output_folder(str(tmp_path / "a" / "b"))
    assert not (tmp_path / "a").exists()


def test_an_output_folder_that_is_a_file_is_refused(tmp_path: Path) -> None:
    (tmp_path / "f").write_text("")
    with pytest.raises(OutputPathError, match="exists and is not a folder"):
        check_output_folder(str(tmp_path / "f"))
    with pytest.raises(OutputPathError, match="empty path"):
        check_output_folder("")


def test_the_error_is_a_package_error() -> None:
    assert issubclass(OutputPathError, MtrDynError)
