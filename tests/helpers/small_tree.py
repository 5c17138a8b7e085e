"""The small test tree with every joint type (revolute, prismatic, continuous, fixed and
a branch), and a fixed q away from its singularities.

Link names: "c" is the tip of the chain base -> a -> b -> c, "d" a fixed link merged
into "a".
"""

from __future__ import annotations

import functools
import math

import numpy as np

import mtr_dyn


def _link(name: str, mass: float, com: str) -> str:
    return (
        f'<link name="{name}"><inertial><origin xyz="{com}" rpy="0.1 0.2 0.3"/>'
        f'<mass value="{mass}"/><inertia ixx="0.02" ixy="0.001" ixz="0" iyy="0.03" iyz="0" '
        'izz="0.025"/></inertial></link>'
    )


def _joint(name: str, kind: str, parent: str, child: str, xyz: str, axis: str) -> str:
    limit = '<limit lower="-2" upper="2" effort="1" velocity="1"/>' if kind != "continuous" else ""
    return (
        f'<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/>'
        f'<origin xyz="{xyz}" rpy="0.3 -0.2 0.1"/><axis xyz="{axis}"/>{limit}</joint>'
    )


# A small tree with every joint type: revolute, prismatic, continuous, fixed, and a branch.
TREE_URDF = (
    '<robot name="tree">'
    + _link("base", 2.0, "0 0 0.1")
    + _link("a", 1.0, "0.1 0 0")
    + _link("b", 0.5, "0 0.1 0")
    + _link("c", 0.3, "0 0 0.1")
    + _link("d", 0.2, "0.05 0 0")
    + _joint("ja", "revolute", "base", "a", "0 0 0.2", "0 0 1")
    + _joint("jb", "prismatic", "a", "b", "0.3 0 0", "1 0 0")
    + _joint("jc", "continuous", "b", "c", "0 0.2 0", "0 1 1")
    + _joint("jd", "fixed", "a", "d", "0 0.1 0", "1 0 0")
    + "</robot>"
)

#: The tip of the chain base -> a -> b -> c.
TIP = "c"


@functools.cache
def tree(floating: bool) -> mtr_dyn.Robot:
    """The tree, on a fixed or a floating base (parsed once per flag)."""
    return mtr_dyn.robot_from_urdf_text(TREE_URDF, floating, file="tree.urdf")


def fixed_q(robot: mtr_dyn.Robot) -> np.ndarray:
    """A fixed q away from singularities: joints at 0.3, base turned by 0.5 rad."""
    q = np.full(robot.nq, 0.3)
    if robot.floating_base:
        q[3:7] = [math.sin(0.25), 0.0, 0.0, math.cos(0.25)]
    return q
