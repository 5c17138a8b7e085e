"""The batching rule of every public function: a (B, n) batch gives the stack of the
B single-state results (same arithmetic per state), and a single state (n,) gives
unbatched shapes. Also: a bad velocity-sized argument is named in the error."""

from __future__ import annotations

import numpy as np
import pytest
from helpers.small_tree import tree

import mtr_dyn
from mtr_dyn.dynamics import euler_lagrange as dyn
from mtr_dyn.dynamics.newton_euler import newton_euler

B = 4  # differs from nq (3 fixed, 10 floating), so a swapped axis cannot pass


def _robot_and_states(floating: bool):
    robot = tree(floating)
    rng = np.random.default_rng(5)
    qs = np.zeros((B, robot.nq))
    qs[:, robot.base_nq :] = rng.uniform(-1.0, 1.0, (B, robot.n_joints))
    if floating:
        qs[:, 0:3] = rng.uniform(-1.0, 1.0, (B, 3))
        quat = rng.normal(size=(B, 4))
        qs[:, 3:7] = quat / np.linalg.norm(quat, axis=1, keepdims=True)
    v = rng.uniform(-1.0, 1.0, (B, robot.nv))
    a = rng.uniform(-1.0, 1.0, (B, robot.nv))
    return robot, qs, v, a


CALLS = {
    "mass_matrix": lambda r, q, v, a: dyn.mass_matrix(r, q),
    "mass_matrix_derivatives": lambda r, q, v, a: dyn.mass_matrix_derivatives(r, q),
    "christoffel": lambda r, q, v, a: dyn.christoffel(r, q),
    "coriolis_matrix": lambda r, q, v, a: dyn.coriolis_matrix(r, q, v),
    "mass_matrix_rate": lambda r, q, v, a: dyn.mass_matrix_rate(r, q, v),
    "gravity_vector": lambda r, q, v, a: dyn.gravity_vector(r, q),
    "coriolis_forces": lambda r, q, v, a: dyn.coriolis_forces(r, q, v),
    "bias_forces": lambda r, q, v, a: dyn.bias_forces(r, q, v),
    "inverse_dynamics": lambda r, q, v, a: dyn.inverse_dynamics(r, q, v, a),
    "forward_dynamics": lambda r, q, v, a: dyn.forward_dynamics(r, q, v, a),
    "kinetic_energy": lambda r, q, v, a: dyn.kinetic_energy(r, q, v),
    "potential_energy": lambda r, q, v, a: dyn.potential_energy(r, q),
    "newton_euler": lambda r, q, v, a: newton_euler(r, q, v, a),
    "link_pose": lambda r, q, v, a: mtr_dyn.link_pose(r, q, r.bodies[-1].name),
    "geometric_jacobian": lambda r, q, v, a: mtr_dyn.geometric_jacobian(r, q, r.bodies[-1].name),
    "link_jacobians": lambda r, q, v, a: mtr_dyn.link_jacobians(r, q),
}


@pytest.mark.parametrize("floating", [False, True], ids=["fixed", "floating"])
@pytest.mark.parametrize("name", sorted(CALLS))
def test_batch_is_the_stack_of_single_states(name: str, floating: bool) -> None:
    robot, q, v, a = _robot_and_states(floating)
    f = CALLS[name]
    batched = np.asarray(f(robot, q, v, a))
    singles = [np.asarray(f(robot, q[i], v[i], a[i])) for i in range(B)]
    assert batched.shape == (B,) + singles[0].shape
    for i in range(B):
        # Chunked or not, each state goes through the same operations: equal to
        # round-off of the largest entry (BLAS may block a batch differently).
        scale = max(float(np.max(np.abs(singles[i]), initial=0.0)), 1.0)
        np.testing.assert_allclose(batched[i], singles[i], rtol=0, atol=1e-13 * scale)


@pytest.mark.parametrize(
    ("call", "argument"),
    [
        (lambda r, q, bad: dyn.coriolis_matrix(r, q, bad), "qd"),
        (lambda r, q, bad: dyn.bias_forces(r, q, bad), "qd"),
        (lambda r, q, bad: dyn.inverse_dynamics(r, q, np.zeros(r.nv), bad), "qdd"),
        (lambda r, q, bad: dyn.forward_dynamics(r, q, np.zeros(r.nv), bad), "tau"),
        (lambda r, q, bad: newton_euler(r, q, bad, np.zeros(r.nv)), "qd"),
        (lambda r, q, bad: newton_euler(r, q, np.zeros(r.nv), bad), "qdd"),
    ],
)
def test_a_bad_argument_is_named(call, argument: str) -> None:
    robot, q, _, _ = _robot_and_states(False)
    with pytest.raises(mtr_dyn.StateError, match=rf"^{argument} of robot"):
        call(robot, q[0], np.zeros(robot.nv + 1))
