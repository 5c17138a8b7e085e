"""The numpy groups (the numpy path of D, g and the bias) against the independent routes:
the literal per-body sum of the Christoffel module (D), the numpy Newton-Euler (bias and
τ), and each other (τ = D a + C q̇ + g)."""

from __future__ import annotations

import numpy as np
import pytest
from helpers.tolerances import algorithm_rtol, rel_err, sum_rtol

import mtr_dyn
from mtr_dyn.dynamics.euler_lagrange import coriolis_matrix_tensor
from mtr_dyn.dynamics.fast import numpy_groups
from mtr_dyn.dynamics.newton_euler import newton_euler
from mtr_dyn.io import textbook


def _states(robot: mtr_dyn.Robot, n: int, seed: int) -> tuple[np.ndarray, ...]:
    rng = np.random.default_rng(seed)
    q = np.stack([mtr_dyn.random_configuration(robot, rng) for _ in range(n)])
    return q, rng.uniform(-1, 1, (n, robot.nv)), rng.uniform(-1, 1, (n, robot.nv))


ROBOTS = {"puma560": textbook.puma560(motor_inertia=True), "stanford": textbook.stanford_arm()}


@pytest.mark.parametrize("name", ROBOTS)
def test_literal_mass_matrix_is_symmetric_and_holds_the_inverse_dynamics(name: str) -> None:
    robot = ROBOTS[name]
    q, v, a = _states(robot, 5, 1)
    D = numpy_groups.mass_matrix_literal(robot, q)
    assert rel_err(D, np.swapaxes(D, 1, 2)) <= sum_rtol(len(robot.bodies))
    # D a = τ(q, v, a) − τ(q, v, 0): the numpy Newton-Euler, a different algorithm.
    Da = newton_euler(robot, q, v, a) - newton_euler(robot, q, v, np.zeros_like(a))
    scale = np.abs(D).max() * np.abs(a).max() + np.abs(Da).max()
    assert rel_err(np.einsum("bij,bj->bi", D, a), Da, scale) <= algorithm_rtol(len(robot.bodies))


@pytest.mark.parametrize("name", ROBOTS)
def test_bias_is_the_christoffel_term_plus_gravity(name: str) -> None:
    robot = ROBOTS[name]
    q, v, _ = _states(robot, 5, 2)
    b = numpy_groups.bias(robot, q, v)
    C = coriolis_matrix_tensor(robot, q, v)  # the Christoffel tensor route
    expected = np.einsum("bij,bj->bi", C, v) + numpy_groups.gravity(robot, q)
    assert rel_err(b, expected, np.abs(expected).max() + 1.0) <= algorithm_rtol(len(robot.bodies))


def test_tau_with_an_acceleration_is_the_sum_of_its_terms() -> None:
    robot = ROBOTS["puma560"]
    q, v, a = _states(robot, 4, 3)
    tau = numpy_groups.bias(robot, q, v, a)
    D = numpy_groups.mass_matrix_literal(robot, q)
    expected = np.einsum("bij,bj->bi", D, a) + numpy_groups.bias(robot, q, v)
    assert rel_err(tau, expected, np.abs(expected).max()) <= sum_rtol(len(robot.bodies))


def test_gravity_of_a_vertical_prismatic_axis_is_the_weight_above_it() -> None:
    robot = textbook.cartesian_pp(2.0, 3.0, g=9.81)  # the lecture's Cartesian PP robot
    q = np.array([[0.3, -0.2]])
    assert rel_err(numpy_groups.gravity(robot, q), [[9.81 * 5.0, 0.0]]) <= sum_rtol(2)


def test_a_chunk_larger_than_a_pass_gives_the_same_numbers() -> None:
    robot = ROBOTS["stanford"]
    q, v, _ = _states(robot, 6, 4)
    whole = numpy_groups.bias(robot, q, v)
    parts = np.concatenate([numpy_groups.bias(robot, q[i : i + 1], v[i : i + 1]) for i in range(6)])
    assert np.array_equal(whole, parts)
