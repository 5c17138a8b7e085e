"""validation/compare.py: the relative, norm-wise comparison and its laws, on hand-made
arrays (the tolerance the check names, the floor, per-sample tolerances)."""

from __future__ import annotations

import numpy as np
import pytest
from helpers.strategies import JOINT_TYPES, configurations, random_urdf
from hypothesis import given, settings
from hypothesis import strategies as st

from mtr_dyn.dynamics import euler_lagrange as dyn
from mtr_dyn.io.urdf import robot_from_urdf_text
from mtr_dyn.model.robot import Robot
from mtr_dyn.validation.compare import (
    REL_FLOOR_FRACTION,
    compare,
    compare_all,
    constant_mass_matrix,
    pair_tolerance,
    trivially_zero,
    zero_gravity_structure,
)
from mtr_dyn.validation.results import TOLERANCES, RobotResult


def test_relative_error_is_the_difference_over_the_larger_norm() -> None:
    x = np.array([[3.0, 4.0], [1.0, 0.0]])  # norms 5 and 1
    y = np.array([[3.0, 4.0 + 1e-12], [1.0 + 2e-12, 0.0]])
    c = compare("gravity", "a~b", x, y)
    assert c.quantity == "gravity" and c.pair == "a~b"
    assert c.rel_per_sample[0] == pytest.approx(1e-12 / 5, rel=1e-3)
    # Sample 1's norm (1) is above the floor 1e-3 * 5: its own scale.
    assert c.rel_per_sample[1] == pytest.approx(2e-12 / (1 + 2e-12), rel=1e-3)
    assert c.max_rel == max(c.rel_per_sample) and c.worst_sample == 1
    assert c.max_abs == pytest.approx(2e-12, rel=1e-3)
    assert c.passed and c.tolerance == TOLERANCES["gravity"]


def test_symmetric_and_invariant_under_a_common_scale() -> None:
    rng = np.random.default_rng(0)
    x, y = rng.normal(size=(4, 3, 3)), rng.normal(size=(4, 3, 3))
    a, b = compare("mass_matrix", "p", x, y), compare("mass_matrix", "p", y, x)
    np.testing.assert_allclose(a.rel_per_sample, b.rel_per_sample)
    s = compare("mass_matrix", "p", 1e6 * x, 1e6 * y)
    np.testing.assert_allclose(s.rel_per_sample, a.rel_per_sample, rtol=1e-12)


def test_a_sample_near_zero_is_judged_against_the_floor() -> None:
    # Sample 0 is zero by symmetry but carries round-off 1e-15; sample 1 has scale 1.
    x = np.array([[0.0], [1.0]])
    y = np.array([[1e-15], [1.0]])
    c = compare("gravity", "p", x, y)
    assert c.rel_per_sample[0] == pytest.approx(1e-15 / REL_FLOOR_FRACTION)
    assert c.passed
    # The robot's own scale floor makes it smaller still.
    c2 = compare("gravity", "p", x[:1], y[:1], scale_floor=10.0)
    assert c2.rel_per_sample[0] == pytest.approx(1e-16)


def test_a_difference_above_the_tolerance_fails_at_its_sample() -> None:
    x = np.ones((3, 2))
    y = x.copy()
    y[2, 0] += 1e-6
    c = compare("gravity", "p", x, y)
    assert not c.passed and c.worst_sample == 2
    # A per-sample tolerance wide enough passes it; the reported tolerance is the widest.
    c2 = compare("gravity", "p", x, y, tol=np.array([1e-10, 1e-10, 1e-5]))
    assert c2.passed and c2.tolerance == 1e-5


def test_pair_tolerance_is_the_default_unless_a_solve_or_fd_widens_it() -> None:
    assert pair_tolerance("mass_matrix", False, np.array([1e-3]), 1) is None
    wide = np.array([1e-8, 1e-7])
    np.testing.assert_array_equal(pair_tolerance("forward_dynamics", False, wide, 2), wide)


# ------------------------------------------------------------ zero by structure --
#: D and g of one model at two states, equal to float64 round-off: a handful of
#: products of O(1) numbers per entry, ~1e-15 relative; 1e-12 leaves margin.
STRUCTURE_RTOL = 1e-12

_LINK = (
    '<link name="{n}"><inertial><origin xyz="0.03 -0.02 0.05" rpy="0.2 0.1 0.3"/>'
    '<mass value="{m}"/><inertia ixx="0.02" ixy="0.001" ixz="0" iyy="0.03" iyz="0" '
    'izz="0.025"/></inertial></link>'
)


def _joint_text(name: str, kind: str, parent: str, child: str, axis: str, rpy: str) -> str:
    return (
        f'<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/>'
        f'<origin xyz="0.1 0.05 0.2" rpy="{rpy}"/><axis xyz="{axis}"/>'
        '<limit lower="-1" upper="1" effort="1" velocity="1"/></joint>'
    )


def _robot(joints: list[tuple[str, str, str, str]], rpy: str = "0 0 0") -> Robot:
    """Links ``base`` and one per joint's child; ``joints``: (kind, parent, child, axis)."""
    links = ["base"] + [c for _, _, c, _ in joints]
    text = (
        '<robot name="r">'
        + "".join(_LINK.format(n=n, m=1.0 + i) for i, n in enumerate(links))
        + "".join(
            _joint_text(f"j{i}", k, p, c, a, rpy) for i, (k, p, c, a) in enumerate(joints)
        )
        + "</robot>"
    )
    return robot_from_urdf_text(text, False, file="r.urdf")


def _varies(values: np.ndarray) -> float:
    """Largest difference from the first sample, relative to the largest value."""
    scale = max(float(np.max(np.abs(values))), 1e-300)
    return float(np.max(np.abs(values - values[:1]))) / scale


GRIPPER = [("prismatic", "base", "left", "0 1 0"), ("prismatic", "base", "right", "0 -1 0")]
TWO_FINGERS = [("revolute", "base", "left", "0 0 1"), ("revolute", "base", "right", "1 0 0")]
ELBOW = [("revolute", "base", "upper", "0 0 1"), ("revolute", "upper", "fore", "0 0 1")]
SCARA = [*ELBOW, ("prismatic", "fore", "slide", "1 0 0")]
SLIDE_THEN_TURN = [("prismatic", "base", "cart", "1 0 0"), ("revolute", "cart", "arm", "0 1 0")]


@pytest.mark.parametrize(
    ("joints", "constant"),
    [(GRIPPER, True), (TWO_FINGERS, True), (ELBOW, False), (SCARA, False),
     (SLIDE_THEN_TURN, False)],
)
def test_a_constant_mass_matrix_is_found_by_structure_and_is_constant(
    joints: list, constant: bool
) -> None:
    """Two independent fingers (prismatic, or revolute on separate branches) have a
    constant D, so C ≡ 0; a rotation with a moving joint above or below it does not.
    Each verdict is checked against D itself at random states."""
    robot = _robot(joints)
    q = np.random.default_rng(1).uniform(-1, 1, (6, robot.nq))
    D = dyn.mass_matrix(robot, q)
    said = constant_mass_matrix(robot)
    assert (said is not None) == constant
    if constant:
        assert said.startswith("zero by structure") and _varies(D) <= STRUCTURE_RTOL
        assert trivially_zero(robot)["coriolis"] == said
    else:
        assert _varies(D) > 1e-3 and "coriolis" not in trivially_zero(robot)


def test_axes_that_never_feel_gravity_are_found_and_a_tilt_is_not() -> None:
    """A SCARA (vertical revolute axes, a horizontal slide) has g(q) ≡ 0 though D
    varies; tilting the joints by 0.01 rad makes g nonzero, and the structure is not
    claimed."""
    robot = _robot(SCARA)
    q = np.random.default_rng(2).uniform(-1, 1, (6, robot.nq))
    assert zero_gravity_structure(robot) is not None
    g = dyn.gravity_vector(robot, q)
    assert float(np.max(np.abs(g))) <= STRUCTURE_RTOL * robot.mass * 9.81
    zero = trivially_zero(robot)
    assert zero["gravity"] == zero["gravity_derivatives"] == zero_gravity_structure(robot)
    assert "potential_energy" not in zero  # P is constant, not zero: still compared
    tilted = _robot(SCARA, rpy="0.01 0 0")
    assert zero_gravity_structure(tilted) is None
    assert float(np.max(np.abs(dyn.gravity_vector(tilted, q)))) > 1e-3


@settings(max_examples=40, deadline=None)
@given(
    st.data(),
    st.sampled_from([("prismatic", "fixed"), ("revolute", "fixed"), JOINT_TYPES]),
)
def test_whatever_the_structure_claims_holds_at_random_states(
    data: st.DataObject, types: tuple[str, ...]
) -> None:
    """On random fixed-base trees: where a constant D or a g ≡ 0 is claimed, D is the
    same and g is zero at random states (the claim is never wrong); an all-prismatic
    tree is always found constant."""
    rr = data.draw(random_urdf(max_bodies=5, floating_base=False, joint_types=types))
    robot = robot_from_urdf_text(rr.urdf, False, file="random.urdf")
    q = np.stack([data.draw(configurations(robot)) for _ in range(3)])
    if constant_mass_matrix(robot) is not None:
        assert _varies(dyn.mass_matrix(robot, q)) <= STRUCTURE_RTOL
    if zero_gravity_structure(robot) is not None:
        g = dyn.gravity_vector(robot, q)
        assert float(np.max(np.abs(g))) <= STRUCTURE_RTOL * robot.mass * 9.81
    if types == ("prismatic", "fixed"):
        assert constant_mass_matrix(robot) is not None


def test_round_off_on_a_zero_by_structure_is_not_compared_but_a_value_is() -> None:
    """C q̇ of the gripper: ours and an engine's round-off (1e-20) is "not compared:
    zero by structure", never agreement; an engine that gives a real C q̇ there is
    compared, and fails."""
    robot = _robot(GRIPPER)
    q = np.zeros((2, robot.nq))
    M = dyn.mass_matrix(robot, q)
    zero = np.zeros((2, robot.nv))
    for other, compared in ((zero + 1e-20, False), (zero + 0.5, True)):
        res = RobotResult("gripper", "urdf", robot.nq, robot.nv, "agree", None)
        values = {
            "mtr_dyn": {"mass_matrix": M, "coriolis": zero},
            "pinocchio": {"mass_matrix": M, "coriolis": other},
        }
        compare_all(res, robot, values, q, ("mtr_dyn", "pinocchio"))
        got = [c for c in res.comparisons if c.quantity == "coriolis"]
        skipped = [n for n in res.not_compared if n["quantity"] == "coriolis"]
        assert bool(got) == compared and bool(skipped) != compared
        if compared:
            assert not got[0].passed
        else:
            assert skipped[0]["reason"].startswith("zero by structure: D is constant")
