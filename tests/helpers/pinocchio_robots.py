"""One example-robot-data robot as ours and as Pinocchio's adapter, loaded once per session."""

from __future__ import annotations

import functools

import pytest

#: The robots the derivative tests compare with Pinocchio: fixed arms, a quadruped and
#: the 38-dof floating humanoid.
ROBOTS = ("panda", "ur5", "talos_arm", "solo12", "talos")


@functools.cache
def robot_and_pinocchio(name: str):
    """``(robot, PinocchioRobot)`` for ``name``, in the same joint order (SRDF if any)."""
    pytest.importorskip("example_robot_data")
    from mtr_dyn.engines.pinocchio.adapter import load_pinocchio
    from mtr_dyn.io.registry import load, robot_record

    rec = robot_record(name)
    robot = load(name)
    p = load_pinocchio(
        rec.urdf_path,
        floating_base=rec.free_flyer,
        srdf_path=rec.srdf_path,
        joint_names=robot.joint_names,
    )
    return robot, p
