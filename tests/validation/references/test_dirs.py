"""validation/references/dirs.py: the reference file of a robot, the files of a folder,
the default folder, and the refusals that say what to do."""

from __future__ import annotations

import json

import pytest

from mtr_dyn.validation.references.dirs import (
    check_update_names,
    check_writable_folder,
    find_references_dir,
    reference_files,
    reference_path,
)
from mtr_dyn.validation.references.schema import FORMAT, ReferenceFileError


def test_reference_path_flattens_a_namespaced_name(tmp_path) -> None:
    assert reference_path(tmp_path, "ur5") == tmp_path / "ur5.json"
    assert reference_path(tmp_path, "dm_control/cheetah") == tmp_path / "dm_control_cheetah.json"


def test_reference_files_of_a_folder_and_of_named_robots(tmp_path) -> None:
    for name in ("ur5", "panda"):
        (tmp_path / f"{name}.json").write_text("{}")
    (tmp_path / "notes.txt").write_text("")
    assert reference_files(tmp_path) == [tmp_path / "panda.json", tmp_path / "ur5.json"]
    assert reference_files(tmp_path, ["ur5", "ur5"]) == [tmp_path / "ur5.json"]
    with pytest.raises(ReferenceFileError, match="did you mean 'panda'"):
        reference_files(tmp_path, ["Pandaa"])


def test_a_missing_or_empty_folder_is_refused(tmp_path) -> None:
    with pytest.raises(ReferenceFileError, match="does not exist"):
        reference_files(tmp_path / "nope")
    with pytest.raises(ReferenceFileError, match="no reference files"):
        reference_files(tmp_path)


def test_default_folder_is_the_local_one_then_the_checkouts(tmp_path) -> None:
    local = tmp_path / "work" / "references"
    local.mkdir(parents=True)
    (local / "notes.json").write_text('{"format": 0}')  # not a reference file
    pkg = tmp_path / "elsewhere" / "mtr_dyn"
    pkg.mkdir(parents=True)
    # No reference file here and the package is not in a checkout: refused.
    with pytest.raises(ReferenceFileError, match="no references folder"):
        find_references_dir(tmp_path / "work", pkg)
    # A checkout: pyproject.toml naming mtr_dyn beside the package folder.
    (pkg.parent / "pyproject.toml").write_text('[project]\nname = "mtr-dyn"\n')
    assert find_references_dir(tmp_path / "work", pkg) == pkg.parent / "references"
    # A reference file (its format marker) in ./references wins.
    (local / "ur5.json").write_text(json.dumps({"format": FORMAT}))
    assert find_references_dir(tmp_path / "work", pkg) == local


def test_writable_folder(tmp_path) -> None:
    check_writable_folder(tmp_path / "new")  # can be created: its parent exists
    with pytest.raises(ReferenceFileError, match="does not exist"):
        check_writable_folder(tmp_path / "a" / "b")
    f = tmp_path / "file"
    f.write_text("")
    with pytest.raises(ReferenceFileError, match="not a folder"):
        check_writable_folder(f)


@pytest.mark.engines
def test_update_names_must_be_robots_with_a_urdf() -> None:
    from mtr_dyn.io.registry import UnknownRobotError

    check_update_names(["ur5", "panda"])
    with pytest.raises(UnknownRobotError, match="did you mean 'ur5'"):
        check_update_names(["ur55"])


def test_duplicate_robots_names_every_file_of_one_robot(tmp_path) -> None:
    from mtr_dyn.validation.references.dirs import duplicate_robots

    for stem, robot in (("a", "arm"), ("b", "arm"), ("c", "leg"), ("d", "arm")):
        (tmp_path / f"{stem}.json").write_text(json.dumps({"format": 2, "robot": robot}))
    (tmp_path / "e.json").write_text("not json")
    files = sorted(tmp_path.glob("*.json"))
    (message,) = duplicate_robots(files)
    assert message.startswith("the robot 'arm' is in 3 reference files: ")
    for stem in "abd":
        assert str(tmp_path / f"{stem}.json") in message
    assert "c.json" not in message and "e.json" not in message
    assert duplicate_robots(files[2:]) == []
