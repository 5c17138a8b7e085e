"""Errors of the package, not of numpy or Python (issue 10, items 11 and 15):
unknown link and joint names (UnknownNameError, also a KeyError, with difflib's
close matches), a singular mass matrix (SingularMassMatrixError, also a
LinAlgError, naming the bodies), and targets that are not rotations or poses
(``rotation_vector_from_matrix``, ``solve_ik``).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from helpers.small_tree import TIP, fixed_q, tree

import mtr_dyn
from mtr_dyn.model.rotations import rotation_vector_from_matrix

# ------------------------------------------------------------ unknown names --
LINK_CALLS = {
    "link_pose": lambda r, q, link: mtr_dyn.link_pose(r, q, link),
    "geometric_jacobian": lambda r, q, link: mtr_dyn.geometric_jacobian(r, q, link),
    "link_jacobians": lambda r, q, link: mtr_dyn.link_jacobians(r, q, [TIP, link]),
    "solve_ik": lambda r, q, link: mtr_dyn.solve_ik(r, q, link, np.eye(4)),
    "joint_torques_from_wrench": lambda r, q, link: mtr_dyn.joint_torques_from_wrench(
        r, q, link, np.zeros(6)
    ),
    "static_recursion": lambda r, q, link: mtr_dyn.static_recursion(r, q, link, np.zeros(6)),
}


@pytest.mark.parametrize("name", sorted(LINK_CALLS))
def test_an_unknown_link_is_a_package_error_and_a_key_error(name: str) -> None:
    robot = tree(False)
    with pytest.raises(mtr_dyn.UnknownNameError) as info:
        LINK_CALLS[name](robot, fixed_q(robot), "cc")
    err = info.value
    assert isinstance(err, KeyError) and isinstance(err, mtr_dyn.MtrDynError)
    assert str(err) == (
        "robot 'tree' has no link 'cc' (did you mean 'c'?); links: base, a, b, c, d"
    )
    assert (err.robot, err.kind, err.name, err.suggestions) == ("tree", "link", "cc", ("c",))


def test_an_unknown_joint_is_a_package_error_and_a_key_error() -> None:
    with pytest.raises(KeyError) as info:
        tree(False).joint_index("JA")
    assert isinstance(info.value, mtr_dyn.UnknownNameError)
    assert "robot 'tree' has no joint 'JA'" in str(info.value) and "joints: ja, jb, jc" in str(
        info.value
    )


def test_a_non_string_link_name_is_an_unknown_name() -> None:
    robot = tree(False)
    with pytest.raises(mtr_dyn.UnknownNameError, match="has no link 3"):
        robot.frame(3)  # type: ignore[arg-type]
    with pytest.raises(mtr_dyn.StateError, match="a list of link names"):
        mtr_dyn.link_jacobians(robot, fixed_q(robot), "c")  # type: ignore[arg-type]


def test_a_long_list_of_names_is_cut() -> None:
    names = tuple(f"link_{i}" for i in range(1000))
    err = mtr_dyn.UnknownNameError.lookup("big", "link", "link_x", names)
    assert len(str(err)) < 1000 and "(1000 in all: robot.link_names)" in str(err)


# ------------------------------------------------------- singular mass matrix --
def _massless_tip() -> mtr_dyn.Robot:
    robot = tree(False)
    bodies = list(robot.bodies)
    bodies[-1] = dataclasses.replace(bodies[-1], mass=0.0, inertia=np.zeros((3, 3)))
    return robot.replace(bodies=tuple(bodies))


def test_forward_dynamics_with_a_massless_moving_body_names_it() -> None:
    robot = _massless_tip()
    with pytest.raises(mtr_dyn.SingularMassMatrixError) as info:
        mtr_dyn.forward_dynamics(robot, fixed_q(robot), np.zeros(robot.nv), np.zeros(robot.nv))
    err = info.value
    assert isinstance(err, mtr_dyn.StateError) and isinstance(err, np.linalg.LinAlgError)
    msg = str(err)
    assert "dofs jc move no mass" in msg and "massless bodies: c" in msg


def test_a_singular_state_of_a_batch_is_located() -> None:
    robot = _massless_tip()
    q = np.tile(fixed_q(robot), (3, 1))
    with pytest.raises(mtr_dyn.SingularMassMatrixError, match=r"state 0 of the batch"):
        mtr_dyn.forward_dynamics(robot, q, np.zeros(robot.nv), np.zeros(robot.nv))


def test_armature_makes_the_massless_body_solvable() -> None:
    robot = _massless_tip().replace(armature=np.full(3, 0.1))
    qdd = mtr_dyn.forward_dynamics(robot, fixed_q(robot), np.zeros(3), np.zeros(3))
    assert np.all(np.isfinite(qdd))


# --------------------------------------------------------------- rotations ----
NOT_ROTATIONS = {
    "reflection": np.diag([1.0, 1.0, -1.0]),
    "zero": np.zeros((3, 3)),
    "two_identity": 2.0 * np.eye(3),
    "minus_identity": -np.eye(3),
    "shear": np.array([[1.0, 1e-3, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]),
}


@pytest.mark.parametrize("case", sorted(NOT_ROTATIONS))
def test_rotation_vector_refuses_non_rotations(case: str) -> None:
    with pytest.raises(mtr_dyn.StateError, match="not a rotation"):
        rotation_vector_from_matrix(NOT_ROTATIONS[case])


def test_rotation_vector_refuses_one_bad_matrix_of_a_batch() -> None:
    R = np.stack([np.eye(3), np.diag([1.0, 1.0, -1.0])])
    with pytest.raises(mtr_dyn.StateError, match=r"batch index \(1,\)"):
        rotation_vector_from_matrix(R)


@pytest.mark.parametrize("case", sorted(NOT_ROTATIONS))
def test_solve_ik_refuses_a_target_that_is_not_a_pose(case: str) -> None:
    robot = tree(False)
    T = np.eye(4)
    T[:3, :3] = NOT_ROTATIONS[case]
    with pytest.raises(mtr_dyn.StateError, match="rotation block of T_target is not a rotation"):
        mtr_dyn.solve_ik(robot, fixed_q(robot), TIP, T)


@pytest.mark.parametrize("row", [[0, 0, 0, 0], [0, 0, 0, 2], [1, 0, 0, 1]])
def test_solve_ik_refuses_a_bad_last_row(row) -> None:
    robot = tree(False)
    T = np.eye(4)
    T[3] = row
    with pytest.raises(mtr_dyn.StateError, match="last row"):
        mtr_dyn.solve_ik(robot, fixed_q(robot), TIP, T)


def test_solve_ik_accepts_a_rotation_within_the_tolerance() -> None:
    # A pose the arm reaches, written to 7 digits as in a text file: within
    # ROTATION_TOL of SO(3); the solver works on its nearest rotation and converges.
    from mtr_dyn.io.textbook import puma560
    from mtr_dyn.model.rotations import ROTATION_TOL

    robot = puma560()
    q_star = np.array([0.3, -0.5, 0.4, 0.8, -0.9, 0.2])
    T = np.round(mtr_dyn.link_pose(robot, q_star, "link6"), 7)
    err = np.max(np.abs(T[:3, :3].T @ T[:3, :3] - np.eye(3)))
    assert 1e-12 < err < ROTATION_TOL
    res = mtr_dyn.solve_ik(robot, q_star + 0.1, "link6", T)
    assert res.converged


@pytest.mark.parametrize(
    "kw", [{"tol_pos": math.nan}, {"tol_rot": -1.0}, {"step_limit": 0.0}, {"damping": math.inf},
           {"singular_threshold": 1j}, {"max_steps": 2.5}, {"max_steps": -1}],
    ids=lambda kw: "-".join(f"{k}={v}" for k, v in kw.items()),
)  # fmt: skip
def test_solve_ik_refuses_bad_parameters(kw) -> None:
    robot = tree(False)
    with pytest.raises(mtr_dyn.StateError, match=next(iter(kw))):
        mtr_dyn.solve_ik(robot, fixed_q(robot), TIP, np.eye(4), **kw)
