"""The registry of standard robots (mtr_dyn.io.registry) against example-robot-data."""

from __future__ import annotations

import numpy as np
import pytest

from mtr_dyn.errors import MtrDynError
from mtr_dyn.io import registry as robots

pytestmark = pytest.mark.engines

#: example-robot-data-loaders 5.0.0 lists 72 robots; fewer means files went missing.
MIN_ROBOTS = 60
#: Armature is parsed from decimal text; both sides do the same float product.
ARMATURE_RTOL = 1e-12


def test_registry_lists_the_standard_robots() -> None:
    import example_robot_data

    records = robots.standard_robots()
    names = [r.name for r in records]
    assert len(records) >= MIN_ROBOTS
    assert names == sorted(names)
    assert set(names) == set(example_robot_data.ROBOTS)


def _records_or_placeholder() -> list:
    """The records, or one placeholder that the ``engines`` marker skips (or fails on CI)."""
    try:
        return list(robots.standard_robots())
    except robots.RobotDataMissingError:
        return [pytest.param(None, id="example_robot_data-missing")]


@pytest.mark.parametrize("record", _records_or_placeholder(), ids=lambda r: r.name)
def test_record_files_exist(record: robots.RobotRecord) -> None:
    assert record.description_path.is_absolute()
    assert record.description_path.is_file()
    assert (record.urdf_path is None) != (record.sdf_path is None)
    if record.srdf_path is not None:
        assert record.srdf_path.is_file()
    assert record.package_dir.is_dir()


def test_unknown_robot_names_the_valid_ones() -> None:
    with pytest.raises(ValueError, match="talos_arm") as info:
        robots.robot_record("no_such_robot")
    assert isinstance(info.value, MtrDynError)


def test_one_record_scans_its_own_urdf_only(monkeypatch: pytest.MonkeyPatch) -> None:
    """``robot_record("panda")`` (what ``check --robot panda`` asks) reads panda's URDF,
    not the registry's 70; and it is the record ``standard_robots`` lists."""
    scanned: list[str] = []
    real = robots._scan_urdf
    monkeypatch.setattr(robots, "_scan_urdf", lambda p: scanned.append(p.name) or real(p))
    robots._record_of.cache_clear()
    try:
        record = robots.robot_record("panda")
        assert scanned == [record.urdf_path.name]
        assert record in robots.standard_robots()
    finally:
        robots._record_of.cache_clear()


def test_robot_data_version() -> None:
    assert robots.robot_data_version().count(".") >= 1


def test_srdf_armature_matches_loader_for_talos_arm() -> None:
    """srdf_armature reproduces model.armature of example_robot_data.load('talos_arm')."""
    import example_robot_data

    record = robots.robot_record("talos_arm")
    assert record.has_rotor_parameters and record.srdf_path is not None
    model = example_robot_data.load("talos_arm").model  # slow: reads meshes
    names = [model.names[j] for j in range(1, model.njoints)]
    ours = robots.srdf_armature(record.srdf_path, names)
    theirs = {
        model.names[j]: float(model.armature[model.idx_vs[j]]) for j in range(1, model.njoints)
    }
    assert any(value != 0.0 for value in ours.values())
    np.testing.assert_allclose(
        [ours[n] for n in names], [theirs[n] for n in names], rtol=ARMATURE_RTOL, atol=0.0
    )


def test_srdf_armature_is_zero_without_rotor_params() -> None:
    record = robots.robot_record("panda")
    assert record.srdf_path is not None and not record.has_rotor_parameters
    assert set(robots.srdf_armature(record.srdf_path, ["panda_joint1"]).values()) == {0.0}


@pytest.mark.engines
def test_load_by_name_builds_what_the_check_builds() -> None:
    """mtr_dyn.load(name): the URDF, the loader's free flyer and its SRDF armature."""
    import numpy as np

    import mtr_dyn
    from mtr_dyn.validation import load_source_model, standard_sources

    for name in ("talos_arm", "solo12"):
        robot = mtr_dyn.load(name)
        same = load_source_model(standard_sources([name])[0])
        assert robot.name == name and robot.nq == same.nq
        assert robot.floating_base == same.floating_base
        np.testing.assert_array_equal(robot.armature, same.armature)
    assert np.any(mtr_dyn.load("talos_arm").armature > 0)  # the loader reads rotor_params
    assert mtr_dyn.load("solo12").floating_base


@pytest.mark.engines
def test_load_unknown_or_sdf_only_names_the_problem() -> None:
    import mtr_dyn
    from mtr_dyn.io.registry import UnknownRobotError

    with pytest.raises(UnknownRobotError, match="did you mean 'panda'"):
        mtr_dyn.load("Panda")
    with pytest.raises(mtr_dyn.ModelError, match="only an SDF"):
        mtr_dyn.load("cassie")
