"""engines/mujoco/adapter.py: the MuJoCo adapter on a two-link arm worked by hand
(tests/helpers/two_link.py), in our layout; and its URDF helpers on that file."""

from __future__ import annotations

import numpy as np
import pytest
from helpers import two_link as arm

pytestmark = pytest.mark.engines

STATES = [(np.array([0.3, -0.8]), np.array([1.2, -0.4])), (np.array([-2.0, 1.1]),
                                                           np.array([-0.5, 2.0]))]


@pytest.fixture(scope="module")
def robot(tmp_path_factory):
    from mtr_dyn.engines.mujoco.adapter import load_mujoco

    path = arm.write(tmp_path_factory.mktemp("arm"))
    return load_mujoco(path, floating_base=False, joint_names=arm.JOINTS)


def test_dynamics_terms_are_the_hand_worked_ones(robot) -> None:
    assert (robot.nq, robot.nv) == (2, 2)
    for q, v in STATES:
        M = arm.mass_matrix(q)
        np.testing.assert_allclose(robot.mass_matrix(q), M, rtol=1e-10)
        np.testing.assert_allclose(robot.gravity(q), arm.gravity(q), rtol=1e-10, atol=1e-12)
        np.testing.assert_allclose(robot.coriolis(q, v), arm.coriolis(q, v), rtol=1e-10,
                                   atol=1e-12)
        np.testing.assert_allclose(robot.bias_forces(q, v), arm.coriolis(q, v) + arm.gravity(q),
                                   rtol=1e-10, atol=1e-12)
        a = np.array([0.7, -1.3])
        tau = M @ a + arm.coriolis(q, v) + arm.gravity(q)
        np.testing.assert_allclose(robot.inverse_dynamics(q, v, a), tau, rtol=1e-10)
        np.testing.assert_allclose(robot.forward_dynamics(q, v, tau), a, rtol=1e-9)
        assert robot.kinetic_energy(q, v) == pytest.approx(0.5 * v @ M @ v, rel=1e-10)


def test_potential_energy_differences_are_the_hand_worked_ones(robot) -> None:
    (qa, _), (qb, _) = STATES
    assert robot.potential_energy(qb) - robot.potential_energy(qa) == pytest.approx(
        arm.potential_energy(qb) - arm.potential_energy(qa), rel=1e-10)


def test_jacobian_of_the_forearm_origin(robot) -> None:
    q = STATES[0][0]
    s1, c1 = np.sin(q[0]), np.cos(q[0])
    # The forearm's origin at l1 (cos q1, 0, −sin q1): only the shoulder moves it.
    expected = np.array([[-arm.L1 * s1, 0], [0, 0], [-arm.L1 * c1, 0],
                         [0, 0], [1, 1], [0, 0]])
    np.testing.assert_allclose(robot.jacobian(q, "fore"), expected, atol=1e-12)
    (J,) = robot.jacobians(q, ["fore"])
    np.testing.assert_allclose(J, expected, atol=1e-12)


def test_urdf_inertials_and_principal_axes(tmp_path) -> None:
    from mtr_dyn.engines.mujoco.adapter import principal_inertia, urdf_inertials

    inertials = urdf_inertials(arm.write(tmp_path))
    assert inertials["fore"].mass == pytest.approx(arm.M2)
    # A rotated diagonal inertia: the principal moments are the diagonal, and the
    # quaternion (w, x, y, z) is a rotation R with I = R diag Rᵀ.
    rng = np.random.default_rng(2)
    Q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    d = np.array([0.1, 0.2, 0.25])
    I_body = Q @ np.diag(d) @ Q.T
    moments, quat_wxyz = principal_inertia(I_body)
    np.testing.assert_allclose(np.sort(moments), d, rtol=1e-12)
    w, x, y, z = quat_wxyz
    R = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                  [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                  [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])
    np.testing.assert_allclose(R @ np.diag(moments) @ R.T, I_body, atol=1e-12)
