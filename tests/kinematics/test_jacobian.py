"""``mtr_dyn.kinematics.jacobian``: the geometric Jacobian against central differences
of the link pose along each velocity direction (``configuration.integrate``, the
tangent space), for fixed and floating bases, ball joints and points off the origin;
``link_jacobians`` as the stack of ``geometric_jacobian``; refused input."""

from __future__ import annotations

import numpy as np
import pytest
from helpers.ball_robots import ball_tree
from helpers.small_tree import TIP, fixed_q, tree

from mtr_dyn.errors import StateError
from mtr_dyn.kinematics.forward import link_pose
from mtr_dyn.kinematics.jacobian import geometric_jacobian, link_jacobians, link_point
from mtr_dyn.model.configuration import integrate, random_configuration
from mtr_dyn.model.robot import Robot
from mtr_dyn.model.rotations import log_map

# Central differences of step H on metre-scale trees: truncation ~H² ~1e-10, round-off
# ~eps/H ~1e-10; a wrong column (axis, lever arm, frame) is O(1).
H = 1e-5
FD_ATOL = 1e-8


def _fd_jacobian(robot: Robot, q: np.ndarray, link: str, point: np.ndarray) -> np.ndarray:
    """[linear; angular] velocity of ``point`` (link frame) per unit v_k, world axes."""
    cols = []
    for k in range(robot.nv):
        dv = np.zeros(robot.nv)
        dv[k] = H
        Tp = link_pose(robot, integrate(robot, q, dv), link)
        Tm = link_pose(robot, integrate(robot, q, -dv), link)
        lin = (Tp[:3, :3] @ point + Tp[:3, 3] - Tm[:3, :3] @ point - Tm[:3, 3]) / (2 * H)
        ang = log_map(Tp[:3, :3] @ Tm[:3, :3].T) / (2 * H)
        cols.append(np.concatenate([lin, ang]))
    return np.array(cols).T


CASES = {
    "tree fixed": (lambda: tree(False), TIP),
    "tree floating": (lambda: tree(True), TIP),
    "tree merged link": (lambda: tree(True), "d"),
    "ball tree": (lambda: ball_tree(1, kinds=("ball", "revolute", "ball"), floating_base=True),
                  None),
}


@pytest.mark.parametrize("case", sorted(CASES))
@pytest.mark.parametrize("point", [None, (0.05, -0.1, 0.2)], ids=["origin", "point"])
def test_columns_are_the_velocity_of_the_point(case: str, point) -> None:  # noqa: ANN001
    make, link = CASES[case]
    robot = make()
    link = link or robot.bodies[-1].name
    q = random_configuration(robot, np.random.default_rng(5))
    J = geometric_jacobian(robot, q, link, point)
    assert J.shape == (6, robot.nv)
    ref = _fd_jacobian(robot, q, link, np.zeros(3) if point is None else np.array(point))
    np.testing.assert_allclose(J, ref, rtol=0, atol=FD_ATOL)


def test_a_joint_not_on_the_path_has_a_zero_column() -> None:
    robot = tree(False)
    # "d" hangs off "a" (fixed): jb and jc do not move it.
    J = geometric_jacobian(robot, fixed_q(robot), "d")
    moving = [np.any(J[:, k] != 0.0) for k in range(robot.nv)]
    assert moving == [True, False, False]


def test_link_jacobians_are_the_stack_of_geometric_jacobians() -> None:
    robot = tree(True)
    rng = np.random.default_rng(1)
    qs = np.stack([random_configuration(robot, rng) for _ in range(3)])
    names = [TIP, "a", "d"]
    Js = link_jacobians(robot, qs, names)
    assert Js.shape == (3, 3, 6, robot.nv)
    for b in range(3):
        for k, name in enumerate(names):
            np.testing.assert_allclose(Js[b, k], geometric_jacobian(robot, qs[b], name),
                                       rtol=0, atol=1e-13)
    every = link_jacobians(robot, qs[0])
    assert every.shape == (len(robot.bodies), 6, robot.nv)


def test_refused_input() -> None:
    robot = tree(False)
    q = fixed_q(robot)
    with pytest.raises(StateError, match="list of link names"):
        link_jacobians(robot, q, TIP)
    with pytest.raises(StateError, match="3 numbers"):
        geometric_jacobian(robot, q, TIP, (1.0, 2.0))
    with pytest.raises(StateError):
        link_point([0.0, np.nan, 0.0])
    np.testing.assert_array_equal(link_point([1, 2, 3]), [1.0, 2.0, 3.0])
