"""engines/pinocchio/adapter.py: the Pinocchio adapter on a two-link arm worked by hand
(tests/helpers/two_link.py), in our layout; its Coriolis matrix by ``Ṁ = C + Cᵀ``."""

from __future__ import annotations

import numpy as np
import pytest
from helpers import two_link as arm

pytestmark = pytest.mark.engines

STATES = [(np.array([0.3, -0.8]), np.array([1.2, -0.4])), (np.array([-2.0, 1.1]),
                                                           np.array([-0.5, 2.0]))]


@pytest.fixture(scope="module")
def robot(tmp_path_factory):
    from mtr_dyn.engines.pinocchio.adapter import load_pinocchio

    path = arm.write(tmp_path_factory.mktemp("arm"))
    return load_pinocchio(path, floating_base=False, joint_names=arm.JOINTS)


def test_dynamics_terms_are_the_hand_worked_ones(robot) -> None:
    for q, v in STATES:
        M = arm.mass_matrix(q)
        np.testing.assert_allclose(robot.mass_matrix(q), M, rtol=1e-12)
        np.testing.assert_allclose(robot.gravity(q), arm.gravity(q), rtol=1e-12, atol=1e-13)
        np.testing.assert_allclose(robot.coriolis(q, v), arm.coriolis(q, v), rtol=1e-12,
                                   atol=1e-13)
        a = np.array([0.7, -1.3])
        tau = M @ a + arm.coriolis(q, v) + arm.gravity(q)
        np.testing.assert_allclose(robot.inverse_dynamics(q, v, a), tau, rtol=1e-12)
        np.testing.assert_allclose(robot.forward_dynamics(q, v, tau), a, rtol=1e-10)
        assert robot.kinetic_energy(q, v) == pytest.approx(0.5 * v @ M @ v, rel=1e-12)


def test_coriolis_matrix_satisfies_mdot_equals_c_plus_ct(robot) -> None:
    for q, v in STATES:
        C = robot.coriolis_matrix(q, v)
        np.testing.assert_allclose(C @ v, arm.coriolis(q, v), rtol=1e-12, atol=1e-13)
        h = 1e-6
        dM = (arm.mass_matrix(q + h * v) - arm.mass_matrix(q - h * v)) / (2 * h)
        np.testing.assert_allclose(C + C.T, dM, atol=1e-8)


def test_gravity_derivative_is_the_central_difference_of_the_hand_gravity(robot) -> None:
    q, h = STATES[0][0], 1e-6
    fd = np.column_stack([(arm.gravity(q + h * e) - arm.gravity(q - h * e)) / (2 * h)
                          for e in np.eye(2)])
    np.testing.assert_allclose(robot.gravity_derivatives(q), fd, atol=1e-7)


def test_jacobian_and_body_inertias(robot) -> None:
    q = STATES[1][0]
    s1, c1 = np.sin(q[0]), np.cos(q[0])
    expected = np.array([[-arm.L1 * s1, 0], [0, 0], [-arm.L1 * c1, 0],
                         [0, 0], [1, 1], [0, 0]])
    np.testing.assert_allclose(robot.jacobian(q, "fore"), expected, atol=1e-12)
    bodies = {b.link_name: b for b in robot.body_inertias()}
    assert bodies["upper"].mass == pytest.approx(arm.M1)
    assert bodies["fore"].mass == pytest.approx(arm.M2)
    np.testing.assert_allclose(bodies["fore"].com_body, [arm.LC2, 0, 0], atol=1e-15)
    assert bodies["fore"].inertia_com_body[1, 1] == pytest.approx(arm.I2)
    with pytest.raises(KeyError):
        robot.jacobian(q, "no_such_link")
