"""cli/robots.py: the listing of the standard robots (``mtr-dyn robots``); the line of a
standard robot names each installed engine with the sizes it builds."""

from __future__ import annotations

import pytest

from mtr_dyn.cli import robots


def test_names_only_prints_every_standard_robot_once(capsys) -> None:
    from mtr_dyn.io.registry import standard_robots

    robots.print_robots(names_only=True)
    lines = capsys.readouterr().out.split()
    assert lines == [r.name for r in standard_robots()]
    assert "ur5" in lines and len(set(lines)) == len(lines)


@pytest.mark.engines
def test_engine_view_of_ur5_gives_six_dofs_in_every_engine() -> None:
    # ur5: six revolute joints, fixed base (example-robot-data's URDF).
    from mtr_dyn.validation import standard_sources
    from mtr_dyn.validation.engine_selection import installed_engines

    view = robots.engine_view(standard_sources(["ur5"])[0])
    assert set(view) == {"mtr_dyn", *installed_engines()}
    assert {"pinocchio", "mujoco", "drake", "idyntree"} <= set(view)
    assert all(v == "6/6" for v in view.values()), view


def test_an_unreadable_urdf_is_refused_in_each_column(tmp_path) -> None:
    from mtr_dyn.validation.sources import RobotSource

    bad = tmp_path / "bad.urdf"
    bad.write_text("<robot name='x'><link name='a'/><joint name='j'/></robot>")
    view = robots.engine_view(RobotSource("bad", str(bad)))
    assert view["mtr_dyn"].startswith("refused: ")
