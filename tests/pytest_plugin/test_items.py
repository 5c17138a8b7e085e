"""``mtr_dyn.pytest_plugin.items``: the pieces of the plugin's items that run without
pytester: sources read at once (a broken file is reported as such), the finding of a
failed comparison in words, and unique item names. (The plugin in a project run by
pytester: tests/pytest_plugin/test_plugin.py.)"""

from __future__ import annotations

from pathlib import Path

import pytest
from helpers.small_tree import TREE_URDF

from mtr_dyn.errors import ModelError, MtrDynError
from mtr_dyn.pytest_plugin import items
from mtr_dyn.pytest_plugin.items import failure_text, run_check, urdf_source
from mtr_dyn.validation.results import FindingRecord, RobotResult


def test_a_urdf_source_is_read_at_once_and_named_by_its_stem(tmp_path: Path) -> None:
    path = tmp_path / "tree.urdf"
    path.write_text(TREE_URDF)
    src = urdf_source(path)
    assert (src.name, src.floating_base) == ("tree", False)
    assert Path(src.urdf_path) == path.resolve()
    assert urdf_source(path, True, name="other").name == "other"
    bad = tmp_path / "bad.urdf"
    bad.write_text("<robot name='x'><link name='a'/><joint name='j'/></robot>")
    with pytest.raises(ModelError):
        urdf_source(bad)


def test_run_check_needs_a_file() -> None:
    with pytest.raises(MtrDynError, match="give urdf= or mjcf="):
        run_check()


def _result(**extra: object) -> RobotResult:
    return RobotResult("arm", "urdf", 2, 2, "disagree", None, **extra)  # type: ignore[arg-type]


def test_the_failure_text_starts_with_the_diagnosis_and_lists_the_vote() -> None:
    res = _result(
        findings=[
            FindingRecord("quantity_disagrees", None, "gravity mtr_dyn~mujoco: 3e-3 on link2"),
            FindingRecord("body_model_differs", "link2", "mass 1.0 vs 1.5 kg"),
            FindingRecord("body_model_differs", "link1", "not the voted body"),
            FindingRecord("note", None, "no body: not listed"),
        ],
        votes=[{"quantity": "gravity", "text": "mujoco differs from the other two",
                "body": "link2"}],
        urdf_path="/models/arm.urdf",
    )
    lines = failure_text(res, "gravity", "mtr_dyn~mujoco").splitlines()
    assert lines[0] == "arm: gravity mtr_dyn~mujoco: 3e-3 on link2"
    assert lines[1] == "vote: mujoco differs from the other two"
    assert lines[2] == "  mass 1.0 vs 1.5 kg"
    assert "not the voted body" not in "\n".join(lines[:3])
    assert lines[-1] == "model file: /models/arm.urdf"


def test_a_failure_without_findings_says_which_comparison() -> None:
    assert failure_text(_result(), "mass_matrix", "a~b") == "arm: mass_matrix a~b disagrees"


def test_item_names_are_made_unique() -> None:
    taken: set[str] = set()
    names = [items._unique_name(n, taken) for n in ("arm", "arm", "refs", "arm")]
    assert names == ["arm", "arm-2", "refs-2", "arm-3"]
    assert taken == set(names)


def test_a_model_item_is_collected_only_for_a_model_with_an_error_finding(
    tmp_path: Path,
) -> None:
    good = tmp_path / "tree.urdf"
    good.write_text(TREE_URDF)
    assert not items.invalid_at_read(urdf_source(good))
    # The first <inertia> made to break the triangle inequality (1 + 1 < 5 kg m²).
    head, tail = TREE_URDF.split("<inertia ", 1)
    bad = tmp_path / "bad.urdf"
    bad.write_text(head + '<inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="5"/>'
                   + tail.split("/>", 1)[1])
    assert items.invalid_at_read(urdf_source(bad))
