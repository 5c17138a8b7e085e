"""``mtr_dyn.io.textbook``: the textbook arms have the closed forms their docstrings
and the lecture give (worked out here by hand, not read from the module): the
Cartesian PP robot's D, P and Jacobian, the planar elbow's tip, the anthropomorphic
arm's det J11 and the spherical wrist's singularity.

The planar elbow's dynamics in closed form: tests/dynamics/test_euler_lagrange.py.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from helpers.strategies import bounded
from hypothesis import given
from hypothesis import strategies as st

from mtr_dyn.dynamics import euler_lagrange as dyn
from mtr_dyn.errors import ModelError
from mtr_dyn.io import textbook
from mtr_dyn.kinematics.forward import link_pose
from mtr_dyn.kinematics.jacobian import geometric_jacobian

# Closed forms of O(1) lengths and masses in float64: round-off ~1e-15.
ATOL = 1e-12

angles = bounded(-math.pi, math.pi)


@given(bounded(0.1, 10.0), bounded(0.1, 10.0), bounded(0.0, 1.0), bounded(-0.5, 0.5))
def test_cartesian_pp_mass_matrix_potential_and_jacobian(m1, m2, q1, q2) -> None:  # noqa: ANN001
    robot = textbook.cartesian_pp(m1, m2)
    q = np.array([q1, q2])
    np.testing.assert_allclose(dyn.mass_matrix(robot, q), np.diag([m1 + m2, m2]), atol=ATOL)
    assert float(dyn.potential_energy(robot, q)) == pytest.approx(
        textbook.G * (m1 + m2) * q1, abs=ATOL * (m1 + m2)
    )
    J = geometric_jacobian(robot, q, "link2")
    np.testing.assert_allclose(J[:3], [[0, 0], [0, 1], [1, 0]], atol=ATOL)
    np.testing.assert_allclose(J[3:], 0.0, atol=ATOL)


@given(bounded(0.1, 2.0), bounded(0.1, 2.0), angles, angles)
def test_planar_elbow_tip_is_l1_c1_plus_l2_c12(l1, l2, q1, q2) -> None:  # noqa: ANN001
    T = link_pose(textbook.planar_elbow(l1, l2), np.array([q1, q2]), "link2")
    tip = [l1 * math.cos(q1) + l2 * math.cos(q1 + q2), l1 * math.sin(q1) + l2 * math.sin(q1 + q2)]
    np.testing.assert_allclose(T[:2, 3], tip, atol=ATOL)
    assert abs(T[2, 3]) < ATOL
    # the last axis points along the second link
    np.testing.assert_allclose(T[:2, 0], [math.cos(q1 + q2), math.sin(q1 + q2)], atol=ATOL)


@given(bounded(0.2, 2.0), bounded(0.2, 2.0), angles, angles, angles)
def test_anthropomorphic_det_j11(a2, a3, q1, q2, q3) -> None:  # noqa: ANN001
    """det of the tip's linear Jacobian: a2 a3 s3 (a2 c2 + a3 c23) (ERRATA 7), up to the
    sign convention; its magnitude and zeros are the arm's singularities."""
    robot = textbook.anthropomorphic_3r(a2, a3)
    J11 = geometric_jacobian(robot, np.array([q1, q2, q3]), "link3")[:3]
    expected = a2 * a3 * math.sin(q3) * (a2 * math.cos(q2) + a3 * math.cos(q2 + q3))
    assert abs(abs(np.linalg.det(J11)) - abs(expected)) < 1e-10


@given(angles, angles, st.sampled_from([0.0, math.pi]))
def test_spherical_wrist_is_singular_when_theta5_aligns_z3_and_z5(t4, t6, t5) -> None:  # noqa: ANN001
    robot = textbook.spherical_wrist()
    J = geometric_jacobian(robot, np.array([t4, t5, t6]), "link3")
    assert np.linalg.matrix_rank(J[3:], tol=1e-9) == 2  # angular part loses a direction


def test_spherical_wrist_away_from_the_singularity_has_full_angular_rank() -> None:
    J = geometric_jacobian(textbook.spherical_wrist(), np.array([0.3, 0.7, -0.2]), "link3")
    assert np.linalg.matrix_rank(J[3:], tol=1e-9) == 3


def test_puma_at_zero_reaches_its_published_dh_offsets() -> None:
    """At q = 0 the standard-DH Puma's wrist centre (link 4's origin) is a2 + a3 along
    x, d3 along z2 and d4 along z3: three orthogonal directions, so its distance from
    the base is √((a2 + a3)² + d3² + d4²) whatever the signs of the α."""
    robot = textbook.puma560()
    a2, a3, d3, d4 = 0.4318, 0.0203, 0.15005, 0.4318
    p = link_pose(robot, np.zeros(6), "link4")[:3, 3]
    assert np.linalg.norm(p) == pytest.approx(math.sqrt((a2 + a3) ** 2 + d3**2 + d4**2),
                                              abs=1e-12)


def test_the_registry_of_arms_and_refused_parameters() -> None:
    arms = textbook.textbook_arms()
    assert {"planar_elbow", "cartesian_pp", "anthropomorphic_3r", "spherical_wrist",
            "stanford_arm", "puma560"} <= set(arms)
    for name, robot in arms.items():
        assert robot.nv > 0, name
        D = dyn.mass_matrix(robot, np.zeros(robot.nq) + 0.1 * (robot.nq > 0))
        assert np.all(np.linalg.eigvalsh(D) > 0), name
    for bad in ({"l1": 0.0}, {"m2": -1.0}, {"l2": math.nan}):
        with pytest.raises(ModelError):
            textbook.planar_elbow(**bad)
