"""``mtr_dyn.dynamics.newton_euler``: recursive Newton-Euler τ against the lecture's
closed-form equations of motion of the planar elbow (tests/helpers/elbow.py), the
compiled path against the numpy reference, and τ affine in q̈ with a mass matrix as
its slope. (τ against Euler-Lagrange on random trees:
tests/dynamics/test_properties.py.)
"""

from __future__ import annotations

import math

import numpy as np
from helpers.elbow import Elbow, elbows
from helpers.small_tree import fixed_q, tree
from hypothesis import given

from mtr_dyn.dynamics.newton_euler import newton_euler, newton_euler_numpy
from mtr_dyn.io import textbook

# Sums of O(force_scale) terms in float64: round-off ~1e-15 relative; a dropped term
# (Coriolis, gravity, the parallel-axis shift) is O(1).
RTOL = 1e-10
# Two orders of the same float64 sums (compiled and numpy): round-off only.
PATH_RTOL = 1e-12


@given(elbows())
def test_the_planar_elbow_gives_the_lectures_equations_of_motion(e: Elbow) -> None:
    tau = newton_euler(e.robot(), e.q, e.qd, e.qdd)
    assert np.max(np.abs(tau - e.tau())) <= RTOL * e.force_scale


@given(elbows())
def test_gravity_false_drops_only_gravity(e: Elbow) -> None:
    robot = e.robot()
    with_g = newton_euler(robot, e.q, e.qd, e.qdd)
    without = newton_euler(robot, e.q, e.qd, e.qdd, gravity=False)
    static = newton_euler(robot, e.q, np.zeros(2), np.zeros(2))
    assert np.max(np.abs(with_g - without - static)) <= RTOL * e.force_scale
    assert np.max(np.abs(static - e.phi())) <= RTOL * e.force_scale


def test_a_pendulum_at_rest_holds_m_g_lc_cos_q() -> None:
    m, lc, g, q = 2.0, 0.3, 9.81, 0.7
    robot = textbook.planar_elbow(1.0, 1.0, lc, 0.5, m, 1e-9, g=g)  # link 2 ~ massless
    tau = newton_euler(robot, [q, 0.0], [0.0, 0.0], [0.0, 0.0])
    assert abs(tau[0] - (m * lc + 1e-9 * 1.5) * g * math.cos(q)) < 1e-9


def test_tau_is_affine_in_qdd_with_a_mass_matrix_as_slope() -> None:
    """Floating tree: τ(q̈ + e_k) − τ(q̈) are the columns of a symmetric positive
    definite matrix whose base linear block is the total mass (v_lin in the base frame
    gives m I whatever the orientation): Newton's law for the whole robot."""
    robot = tree(True)
    q = fixed_q(robot)
    rng = np.random.default_rng(2)
    v = rng.uniform(-1, 1, robot.nv)
    a0 = rng.uniform(-1, 1, robot.nv)
    base = newton_euler(robot, q, v, a0)
    cols = []
    for k in range(robot.nv):
        e = np.zeros(robot.nv)
        e[k] = 1.0
        cols.append(newton_euler(robot, q, v, a0 + e) - base)
    D = np.array(cols).T
    np.testing.assert_allclose(D, D.T, rtol=0, atol=1e-12)  # a mass matrix is symmetric
    assert np.all(np.linalg.eigvalsh(D) > 0)
    # The total mass appears as the base's linear block (v_lin in the body frame).
    np.testing.assert_allclose(D[:3, :3], np.eye(3) * robot.mass, rtol=0, atol=1e-12)


def test_the_compiled_path_matches_the_numpy_reference_and_batches() -> None:
    for floating in (False, True):
        robot = tree(floating)
        rng = np.random.default_rng(4)
        B = 3
        q = np.tile(fixed_q(robot), (B, 1))
        q[:, robot.base_nq :] += rng.uniform(-0.5, 0.5, (B, robot.n_joints))
        v, a = rng.uniform(-1, 1, (B, robot.nv)), rng.uniform(-1, 1, (B, robot.nv))
        ref = newton_euler_numpy(robot, q, v, a)
        got = newton_euler(robot, q, v, a)
        assert got.shape == (B, robot.nv)
        scale = max(1.0, float(np.max(np.abs(ref))))
        assert np.max(np.abs(got - ref)) <= PATH_RTOL * scale
        np.testing.assert_allclose(newton_euler(robot, q[1], v[1], a[1]), got[1], rtol=0,
                                   atol=PATH_RTOL * scale)
