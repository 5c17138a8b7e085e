"""``gravity_derivatives``: the exact ∂g/∂q (issue 14), against four references.

* centred finite differences of our own ``gravity_vector`` along the group increment
  ``integrate(q, ±h e_k)`` (random trees: fixed base, floating base, ball joints);
* the Hessian of P is symmetric on fixed-base 1-dof trees (directions commute);
* Pinocchio's ``computeGeneralizedGravityDerivatives`` on example-robot-data robots
  and on random ball trees built in Pinocchio directly. Measured layout: an
  (nv, nv) matrix ``[i, k] = ∂g_i/∂q_k`` in Pinocchio's own v order and tangent space
  (free flyer: base-frame linear then angular, as ours), same sign as ours: it equals
  ours after ``ours_from_pin_matrix`` (rows and columns permuted), no transpose;
* the planar elbow's closed form, by hand;
* a batch equals the stack of its single states.

The largest error of each property test is recorded (tests/helpers/record.py).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from helpers.ball_robots import ball_tree
from helpers.pinocchio_robots import ROBOTS, robot_and_pinocchio
from helpers.record import record
from helpers.strategies import ball_robots, configurations, robots
from helpers.tolerances import rel_err
from hypothesis import given
from hypothesis import strategies as st

import mtr_dyn
from mtr_dyn.dynamics import euler_lagrange as dyn
from mtr_dyn.io.textbook import planar_elbow
from mtr_dyn.model.configuration import integrate, random_configuration
from mtr_dyn.model.robot import Robot

MIN_MASS, MAX_MASS = 1e-3, 1e3

# Step of the centred difference, rad or m: truncation ~ h² ∂³g/∂q³ ~ 1e-10 M g L,
# round-off ~ eps |g| / h ~ 2e-11 M g L; both far below FD_RTOL.
FD_H = 1e-5
# Centred differences vs the exact ∂g/∂q, norm-wise relative to max(‖FD‖, M |g| L):
# the two error terms above (~1e-10) with margin for trees of 8 bodies and 6 decades
# of mass.
FD_RTOL = 1e-7
# Two float64 evaluations of the same sums on O(1) numbers (masses ≤ 1e3 kg,
# ≤ 40 bodies): round-off ~1e-14 relative; a wrong term is O(1).
PIN_RTOL = 1e-10
# Symmetry of the fixed-base Hessian of P: the same round-off as PIN_RTOL.
SYM_RTOL = 1e-10


def _scale(robot: Robot) -> float:
    """``M |g| L`` with L = 1 m: the size of a gravity torque (N m)."""
    mass = sum(b.mass for b in robot.bodies)
    return mass * float(np.linalg.norm(robot.gravity)) * 1.0


def _central_differences(robot: Robot, q: np.ndarray) -> np.ndarray:
    """Column k: ``(g(q ⊕ h e_k) − g(q ⊕ −h e_k)) / 2h`` (tests only)."""
    eye = np.eye(robot.nv) * FD_H
    cols = [
        dyn.gravity_vector(robot, integrate(robot, q, eye[k]))
        - dyn.gravity_vector(robot, integrate(robot, q, -eye[k]))
        for k in range(robot.nv)
    ]
    return np.array(cols).T / (2 * FD_H)


def _check_fd(robot: Robot, q: np.ndarray, key: str) -> None:
    fd = _central_differences(robot, q)
    err = rel_err(mtr_dyn.gravity_derivatives(robot, q), fd, _scale(robot))
    record(key, err, FD_RTOL)
    assert err <= FD_RTOL


@st.composite
def _cases(draw: st.DrawFn, floating_base: bool | None, ball: bool = False) -> tuple:
    if ball:
        robot = draw(ball_robots(8, floating_base, MIN_MASS, MAX_MASS))
    else:
        robot, _ = draw(robots(8, floating_base, MIN_MASS, MAX_MASS))
    return robot, draw(configurations(robot))


# ------------------------------------------------------- finite differences --
@given(_cases(floating_base=False))
def test_fixed_base_matches_central_differences(case: tuple) -> None:
    _check_fd(*case, "dg/dq fixed base vs central difference of g")


@given(_cases(floating_base=True))
def test_floating_base_matches_central_differences_on_the_group(case: tuple) -> None:
    _check_fd(*case, "dg/dq floating base vs central difference of g (integrate)")


@given(_cases(floating_base=None, ball=True))
def test_ball_joints_match_central_differences_on_the_group(case: tuple) -> None:
    _check_fd(*case, "dg/dq ball joints vs central difference of g (integrate)")


@given(_cases(floating_base=False))
def test_fixed_base_is_the_symmetric_hessian_of_the_potential(case: tuple) -> None:
    robot, q = case
    G = mtr_dyn.gravity_derivatives(robot, q)
    err = rel_err(G, G.T, _scale(robot))
    record("dg/dq fixed base symmetry", err, SYM_RTOL)
    assert err <= SYM_RTOL


def test_floating_base_is_not_symmetric() -> None:
    """The base rotations do not commute: X_k X_i P ≠ X_i X_k P (guards against a
    symmetrised result): the base rows carry Rᵀ g, whose derivative along ω is
    ``(Rᵀ g) × e_k`` while the translation columns are 0."""
    robot = ball_tree(0, kinds=("revolute",), floating_base=True)
    q = random_configuration(robot, np.random.default_rng(0))
    G = mtr_dyn.gravity_derivatives(robot, q)
    assert np.abs(G - G.T).max() > 1e-3 * _scale(robot)


# ---------------------------------------------------------------- Pinocchio --


@pytest.mark.parametrize("name", ROBOTS)
def test_robots_agree_with_pinocchio(name: str) -> None:
    pin = pytest.importorskip("pinocchio")
    from mtr_dyn.engines import conventions as cv

    robot, p = robot_and_pinocchio(name)
    rng = np.random.default_rng(14)
    worst = 0.0
    for _ in range(3):
        q = random_configuration(robot, rng)
        G_pin = np.array(pin.computeGeneralizedGravityDerivatives(p.model, p.data, p._q(q)))
        assert G_pin.shape == (robot.nv, robot.nv)
        G_ours = cv.ours_from_pin_matrix(G_pin, p.layout)
        worst = max(worst, rel_err(mtr_dyn.gravity_derivatives(robot, q), G_ours))
    record(f"dg/dq vs Pinocchio {name}", worst, PIN_RTOL)
    assert worst <= PIN_RTOL


@pytest.mark.parametrize("floating", [False, True])
@pytest.mark.parametrize(
    "kinds",
    [
        ("ball",),
        ("ball", "revolute", "ball", "prismatic"),
        ("revolute", "ball", "ball", "prismatic"),
    ],
)
def test_ball_trees_agree_with_pinocchio(kinds: tuple, floating: bool) -> None:
    """Our tree rebuilt in Pinocchio (same q and v layout: no map needed)."""
    pin = pytest.importorskip("pinocchio")
    from helpers.pinocchio_models import pinocchio_model

    worst = 0.0
    for seed in range(3):
        robot = ball_tree(seed, kinds=kinds, floating_base=floating)
        model, _ = pinocchio_model(robot)
        data = model.createData()
        q = random_configuration(robot, np.random.default_rng(seed))
        G_pin = np.array(pin.computeGeneralizedGravityDerivatives(model, data, q))
        worst = max(worst, rel_err(mtr_dyn.gravity_derivatives(robot, q), G_pin))
    record("dg/dq ball trees vs Pinocchio", worst, PIN_RTOL)
    assert worst <= PIN_RTOL


# -------------------------------------------------------------- closed form --
def test_planar_elbow_closed_form() -> None:
    """g1 = (m1 lc1 + m2 l1) g c1 + m2 lc2 g c12, g2 = m2 lc2 g c12 (gravity −y):
    ∂g1/∂q1 = −(m1 lc1 + m2 l1) g s1 − m2 lc2 g s12, ∂g1/∂q2 = ∂g2/∂q1 = ∂g2/∂q2
    = −m2 lc2 g s12."""
    m1, m2, l1, l2, lc1, lc2, g = 1.3, 0.7, 0.9, 0.6, 0.4, 0.25, 9.81
    robot = planar_elbow(l1, l2, lc1, lc2, m1, m2, g=g)
    for q1, q2 in [(0.3, -0.8), (2.1, 1.4), (-1.0, 0.0)]:
        s1, s12 = math.sin(q1), math.sin(q1 + q2)
        c1, c12 = math.cos(q1), math.cos(q1 + q2)
        # The hand formula for g itself first: the robot is the one assumed.
        g_hand = [(m1 * lc1 + m2 * l1) * g * c1 + m2 * lc2 * g * c12, m2 * lc2 * g * c12]
        np.testing.assert_allclose(dyn.gravity_vector(robot, [q1, q2]), g_hand, atol=1e-12)
        a = -m2 * lc2 * g * s12
        hand = np.array([[-(m1 * lc1 + m2 * l1) * g * s1 + a, a], [a, a]])
        np.testing.assert_allclose(mtr_dyn.gravity_derivatives(robot, [q1, q2]), hand, atol=1e-12)


# -------------------------------------------------------------------- batch --
@given(_cases(floating_base=None, ball=True), st.integers(1, 4))
def test_a_batch_equals_the_stack_of_single_states(case: tuple, B: int) -> None:
    robot, _ = case
    qb = random_configuration(robot, np.random.default_rng(B), size=B)
    stacked = np.stack([mtr_dyn.gravity_derivatives(robot, q) for q in qb])
    batch = mtr_dyn.gravity_derivatives(robot, qb)
    assert batch.shape == (B, robot.nv, robot.nv)
    np.testing.assert_array_equal(batch, stacked)
