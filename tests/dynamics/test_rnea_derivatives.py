"""``mtr_dyn.dynamics.rnea_derivatives``: the spatial cross products against their
matrices written out (Featherstone's ``crm`` and ``crf = −crmᵀ``), and
``inverse_dynamics_derivatives_batch`` against central differences of Newton-Euler τ
along q (``configuration.integrate``) and q̇, on the compiled and the numpy path.
(Against Pinocchio and the lecture's closed forms: tests/dynamics/test_derivatives.py,
test_derivative_closed_forms.py.)
"""

from __future__ import annotations

import numpy as np
import pytest
from helpers.ball_robots import ball_tree
from helpers.small_tree import tree

from mtr_dyn.dynamics.newton_euler import newton_euler_numpy
from mtr_dyn.dynamics.rnea_derivatives import (
    force_cross,
    inverse_dynamics_derivatives_batch,
    motion_cross,
)
from mtr_dyn.model.configuration import integrate, random_configuration

# Central differences of τ (O(10) N m) with step H: truncation ~H² |τ‴|, round-off
# ~eps |τ| / H: ~1e-9 absolute; a missing term of the derivative is O(1).
H = 1e-5
FD_ATOL = 1e-7


def _hat(w: np.ndarray) -> np.ndarray:
    return np.array([[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]])


def _crm(m: np.ndarray) -> np.ndarray:
    """Featherstone's 6x6 motion cross-product matrix of a twist (ω, v)."""
    w, v = m[:3], m[3:]
    out = np.zeros((6, 6))
    out[:3, :3] = _hat(w)
    out[3:, :3] = _hat(v)
    out[3:, 3:] = _hat(w)
    return out


def test_the_cross_products_are_crm_and_minus_crm_transposed() -> None:
    rng = np.random.default_rng(3)
    for _ in range(20):
        m, s, f = rng.normal(size=(3, 6))
        np.testing.assert_allclose(motion_cross(m, s), _crm(m) @ s, atol=1e-14)
        np.testing.assert_allclose(force_cross(m, f), -_crm(m).T @ f, atol=1e-14)
        # duality: the power of a wrench is kept, (m ×* f)·s = −f·(m × s)
        assert force_cross(m, f) @ s == pytest.approx(-f @ motion_cross(m, s), abs=1e-13)
    batch = rng.normal(size=(4, 2, 6))
    np.testing.assert_allclose(motion_cross(batch, batch[::-1])[1, 0],
                               motion_cross(batch[1, 0], batch[2, 0]), atol=1e-15)


ROBOTS = {
    "tree fixed": lambda: tree(False),
    "tree floating": lambda: tree(True),
    "ball tree": lambda: ball_tree(3, kinds=("ball", "revolute", "prismatic"), floating_base=False),
}


@pytest.mark.parametrize("numba", [None, False], ids=["default path", "numpy"])
@pytest.mark.parametrize("name", sorted(ROBOTS))
def test_derivatives_are_the_centred_differences_of_tau(name: str, numba) -> None:  # noqa: ANN001
    robot = ROBOTS[name]()
    rng = np.random.default_rng(6)
    B = 2
    q = np.stack([random_configuration(robot, rng) for _ in range(B)])
    v, a = rng.uniform(-1, 1, (B, robot.nv)), rng.uniform(-1, 1, (B, robot.nv))
    dq, dv = inverse_dynamics_derivatives_batch(robot, q, v, a, numba=numba)
    assert dq.shape == dv.shape == (B, robot.nv, robot.nv)
    for k in range(robot.nv):
        e = np.zeros((B, robot.nv))
        e[:, k] = H
        fd_q = (newton_euler_numpy(robot, integrate(robot, q, e), v, a)
                - newton_euler_numpy(robot, integrate(robot, q, -e), v, a)) / (2 * H)
        fd_v = (newton_euler_numpy(robot, q, v + e, a)
                - newton_euler_numpy(robot, q, v - e, a)) / (2 * H)
        np.testing.assert_allclose(dq[:, :, k], fd_q, rtol=0, atol=FD_ATOL, err_msg=f"q {k}")
        np.testing.assert_allclose(dv[:, :, k], fd_v, rtol=0, atol=FD_ATOL, err_msg=f"v {k}")


def test_without_gravity_and_at_rest_the_derivatives_vanish() -> None:
    robot = tree(True)
    q = random_configuration(robot, np.random.default_rng(1))[None]
    zero = np.zeros((1, robot.nv))
    dq, dv = inverse_dynamics_derivatives_batch(robot, q, zero, zero, gravity=False)
    np.testing.assert_allclose(dq, 0.0, atol=1e-14)
    np.testing.assert_allclose(dv, 0.0, atol=1e-14)
