"""∂τ/∂q, ∂τ/∂q̇ and the forward-dynamics derivatives by hand, from the lecture's D, C, g.

* Planar elbow (lecture "Planar Elbow", gravity along −y as ERRATA 6):
  ``d11 = a + 2b c2``, ``d12 = e + b c2``, ``d22 = e`` with
  ``a = m1 lc1² + m2 (l1² + lc2²) + I1 + I2``, ``b = m2 l1 lc2``, ``e = m2 lc2² + I2``;
  ``h = −b s2``; ``C q̇ = (2h q̇1 q̇2 + h q̇2², −h q̇1²)``;
  ``g = (A c1 + G c12, G c12)``, ``A = (m1 lc1 + m2 l1) g``, ``G = m2 lc2 g``.
  Differentiated by hand (only q2 enters D, ∂h/∂q2 = −b c2):
  ``∂τ1/∂q1 = −A s1 − G s12``, ``∂τ2/∂q1 = −G s12``,
  ``∂τ1/∂q2 = −b s2 (2 q̈1 + q̈2) − b c2 (2 q̇1 q̇2 + q̇2²) − G s12``,
  ``∂τ2/∂q2 = −b s2 q̈1 + b c2 q̇1² − G s12``;
  ``∂τ/∂q̇ = [[2h q̇2, 2h (q̇1 + q̇2)], [−2h q̇1, 0]] = 2C``.
* Cartesian PP (lecture "Example 2D Cartesian (PP)"): D = diag(m1 + m2, m2) and
  φ = (g (m1 + m2), 0) are constant, so ∂τ/∂q = ∂τ/∂q̇ = 0 exactly (every mask of the
  column rules needs a revolute joint); what remains is ∂q̈/∂τ = D⁻¹.
* Planar RP arm (not in the lecture: the smallest arm where a prismatic joint leaves
  nonzero derivatives): joint 1 revolute about z, link 1's com at lc1 along x; joint
  2 slides along link 1's x, link 2's com at the slider (r_c2 = q2 (c1, s1)).
  ``D = diag(a + m2 q2², m2)``, ``a = m1 lc1² + I1 + I2``; c121 = c211 = m2 q2,
  c112 = −m2 q2; ``C q̇ = (2 m2 q2 q̇1 q̇2, −m2 q2 q̇1²)``; ``g = ((m1 lc1 + m2 q2) g c1,
  m2 g s1)``. By hand: ``∂τ1/∂q1 = −(m1 lc1 + m2 q2) g s1``,
  ``∂τ1/∂q2 = 2 m2 q2 q̈1 + 2 m2 q̇1 q̇2 + m2 g c1``, ``∂τ2/∂q1 = m2 g c1``,
  ``∂τ2/∂q2 = −m2 q̇1²``; ``∂τ/∂q̇ = [[2 m2 q2 q̇2, 2 m2 q2 q̇1], [−2 m2 q2 q̇1, 0]]``.

Forward dynamics: ``∂q̈/∂q = −D⁻¹ ∂τ/∂q`` at the q̈ of the given τ (hand D, C, g),
``∂q̈/∂q̇ = −D⁻¹ ∂τ/∂q̇``, ``∂q̈/∂τ = D⁻¹``.

Checked: our route (``mass_matrix_derivatives`` q̈ + ``coriolis_force_derivatives``
+ ``gravity_derivatives``; ``coriolis_force_velocity_derivatives``), the hand ∂²D,
and ``mtr_dyn.inverse_dynamics_derivatives`` / ``forward_dynamics_derivatives``.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from helpers.elbow import Elbow, bounded, elbows
from helpers.record import record
from helpers.tolerances import CLOSED_FORM_RTOL, rel_err
from hypothesis import given
from hypothesis import strategies as st

import mtr_dyn
from mtr_dyn.dynamics import euler_lagrange as dyn
from mtr_dyn.dynamics.mass_matrix_hessian import (
    coriolis_force_derivatives,
    coriolis_force_velocity_derivatives,
    mass_matrix_second_derivatives,
)
from mtr_dyn.io import textbook
from mtr_dyn.model.robot import Body, Joint, Robot

# The derivatives sum per-body terms as large as the inertia scale (m (l1 + l2)² + I)
# that cancel to the entries; CLOSED_FORM_RTOL is relative to that scale (floors).
RTOL = CLOSED_FORM_RTOL


def _ours(robot: Robot, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray) -> tuple:
    """``(∂τ/∂q, ∂τ/∂q̇)`` by the lecture's route in this package's pieces."""
    dD = dyn.mass_matrix_derivatives(robot, q)  # [k, i, j]
    dtau_dq = np.einsum("kij,j->ik", dD, qdd)
    dtau_dq += coriolis_force_derivatives(robot, q, qd) + mtr_dyn.gravity_derivatives(robot, q)
    return dtau_dq, coriolis_force_velocity_derivatives(robot, q, qd)


def _has(name: str) -> None:
    if not hasattr(mtr_dyn, name):
        pytest.skip(f"mtr_dyn.{name} is not in this branch yet (the lead writes it in main)")


class _Case:
    """A robot, a state and its hand formulas: D, c = C q̇, g, ∂τ/∂q, ∂τ/∂q̇."""

    robot: Robot
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    scale: float  # the size of the summed terms of τ and its derivatives (floor)
    inertia: float  # the size of the summed terms of D and its derivatives (floor)

    def D(self) -> np.ndarray: ...
    def c(self) -> np.ndarray: ...
    def g(self) -> np.ndarray: ...
    def dtau_dq(self, qdd: np.ndarray) -> np.ndarray: ...
    def dtau_dqd(self) -> np.ndarray: ...
    def dg_dq(self) -> np.ndarray: ...

    def tau(self) -> np.ndarray:
        return self.D() @ self.qdd + self.c() + self.g()

    def forward(self, tau: np.ndarray) -> tuple:
        """Hand ``(q̈, ∂q̈/∂q, ∂q̈/∂q̇, ∂q̈/∂τ)`` at τ."""
        Dinv = np.linalg.inv(self.D())
        qdd = Dinv @ (tau - self.c() - self.g())
        return qdd, -Dinv @ self.dtau_dq(qdd), -Dinv @ self.dtau_dqd(), Dinv


class _Elbow(_Case):
    def __init__(self, e: Elbow) -> None:
        self.e, self.robot = e, e.robot()
        self.q, self.qd, self.qdd, self.scale = e.q, e.qd, e.qdd, e.force_scale
        self.inertia = e.inertia_scale
        self.b = e.m2 * e.l1 * e.lc2
        self.A = (e.m1 * e.lc1 + e.m2 * e.l1) * e.g
        self.G = e.m2 * e.lc2 * e.g

    def D(self) -> np.ndarray:
        return self.e.D()

    def c(self) -> np.ndarray:
        h, (qd1, qd2) = self.e.h, self.qd
        return np.array([2 * h * qd1 * qd2 + h * qd2**2, -h * qd1**2])

    def g(self) -> np.ndarray:
        return self.e.phi()

    def dtau_dq(self, qdd: np.ndarray) -> np.ndarray:
        b, A, G = self.b, self.A, self.G
        (q1, q2), (qd1, qd2), (a1, a2) = self.q, self.qd, qdd
        s1, s2, c2, s12 = math.sin(q1), math.sin(q2), math.cos(q2), math.sin(q1 + q2)
        return np.array(
            [
                [
                    -A * s1 - G * s12,
                    -b * s2 * (2 * a1 + a2) - b * c2 * (2 * qd1 * qd2 + qd2**2) - G * s12,
                ],
                [-G * s12, -b * s2 * a1 + b * c2 * qd1**2 - G * s12],
            ]
        )

    def dg_dq(self) -> np.ndarray:
        q1, q2 = self.q
        a, b = -self.A * math.sin(q1), -self.G * math.sin(q1 + q2)
        return np.array([[a + b, b], [b, b]])

    def dtau_dqd(self) -> np.ndarray:
        h, (qd1, qd2) = self.e.h, self.qd
        return np.array([[2 * h * qd2, 2 * h * (qd1 + qd2)], [-2 * h * qd1, 0.0]])

    def d2D(self) -> np.ndarray:
        """Only ∂²/∂q2² is nonzero: ``−b c2 [[2, 1], [1, 0]]``."""
        out = np.zeros((2, 2, 2, 2))
        out[1, 1] = -self.b * math.cos(self.q[1]) * np.array([[2.0, 1.0], [1.0, 0.0]])
        return out


def rp_arm(m1: float, m2: float, lc1: float, I1: float, I2: float, g: float) -> Robot:
    """The planar RP arm of the module docstring (inertias isotropic: only I_zz acts)."""
    eye = np.eye(4)
    bodies = (
        Body("base", 0.0, np.zeros(3), np.zeros((3, 3))),
        Body("link1", m1, np.array([lc1, 0.0, 0.0]), I1 * np.eye(3)),
        Body("link2", m2, np.zeros(3), I2 * np.eye(3)),
    )
    joints = (
        Joint("q1", "revolute", 0, 1, eye, np.array([0.0, 0.0, 1.0]), -math.pi, math.pi),
        Joint("q2", "prismatic", 1, 2, eye, np.array([1.0, 0.0, 0.0]), 0.0, 1.0),
    )
    return Robot("planar_rp", bodies, joints, gravity=np.array([0.0, -g, 0.0]))


class _RP(_Case):
    def __init__(self, draw: st.DrawFn) -> None:
        self.m1, self.m2 = draw(bounded(1e-2, 1e2)), draw(bounded(1e-2, 1e2))
        self.lc1 = draw(bounded(0.0, 1.0))
        self.I1 = draw(bounded(0.01, 2.0)) * self.m1 / 12
        self.I2 = draw(bounded(0.01, 2.0)) * self.m2 / 12
        self.grav = draw(bounded(1.0, 20.0))
        self.robot = rp_arm(self.m1, self.m2, self.lc1, self.I1, self.I2, self.grav)
        self.q = np.array([draw(bounded(-math.pi, math.pi)), draw(bounded(0.0, 1.0))])
        self.qd = np.array([draw(bounded(-2.0, 2.0)), draw(bounded(-2.0, 2.0))])
        self.qdd = np.array([draw(bounded(-5.0, 5.0)), draw(bounded(-5.0, 5.0))])
        M = self.m1 + self.m2
        self.inertia = M * 1.0**2 + self.I1 + self.I2  # lengths ≤ 1 m
        self.scale = M * self.grav + self.inertia * (5.0 + 4.0)

    def D(self) -> np.ndarray:
        a = self.m1 * self.lc1**2 + self.I1 + self.I2
        return np.diag([a + self.m2 * self.q[1] ** 2, self.m2])

    def c(self) -> np.ndarray:
        m2, q2, (qd1, qd2) = self.m2, self.q[1], self.qd
        return np.array([2 * m2 * q2 * qd1 * qd2, -m2 * q2 * qd1**2])

    def g(self) -> np.ndarray:
        q1, q2, gr = self.q[0], self.q[1], self.grav
        return np.array(
            [(self.m1 * self.lc1 + self.m2 * q2) * gr * math.cos(q1), self.m2 * gr * math.sin(q1)]
        )

    def dtau_dq(self, qdd: np.ndarray) -> np.ndarray:
        m1, m2, lc1, gr = self.m1, self.m2, self.lc1, self.grav
        (q1, q2), (qd1, qd2) = self.q, self.qd
        s1, c1 = math.sin(q1), math.cos(q1)
        return np.array(
            [
                [
                    -(m1 * lc1 + m2 * q2) * gr * s1,
                    2 * m2 * q2 * qdd[0] + 2 * m2 * qd1 * qd2 + m2 * gr * c1,
                ],
                [m2 * gr * c1, -m2 * qd1**2],
            ]
        )

    def dg_dq(self) -> np.ndarray:
        (q1, q2), gr = self.q, self.grav
        a = -(self.m1 * self.lc1 + self.m2 * q2) * gr * math.sin(q1)
        b = self.m2 * gr * math.cos(q1)
        return np.array([[a, b], [b, 0.0]])

    def dtau_dqd(self) -> np.ndarray:
        m2, q2, (qd1, qd2) = self.m2, self.q[1], self.qd
        return np.array([[2 * m2 * q2 * qd2, 2 * m2 * q2 * qd1], [-2 * m2 * q2 * qd1, 0.0]])

    def d2D(self) -> np.ndarray:
        """Only ∂²d11/∂q2² = 2 m2."""
        out = np.zeros((2, 2, 2, 2))
        out[1, 1, 0, 0] = 2 * self.m2
        return out


@st.composite
def _elbows(draw: st.DrawFn) -> _Case:
    return _Elbow(draw(elbows()))


@st.composite
def _rps(draw: st.DrawFn) -> _Case:
    return _RP(draw)


CASES = {"planar elbow": _elbows(), "planar RP": _rps()}


def _check(key: str, ours: np.ndarray, hand: np.ndarray, floor: float, tol: float = RTOL) -> None:
    err = rel_err(ours, hand, floor)
    record(f"closed form {key}", err, tol)
    assert err <= tol


@pytest.mark.parametrize("arm", CASES)
@given(data=st.data())
def test_hand_equations_of_motion_are_the_robot(arm: str, data) -> None:  # noqa: ANN001
    """The hand D, C q̇ and g are those of the model (so the derivatives below are)."""
    c = data.draw(CASES[arm])
    _check(f"{arm}: tau", dyn.inverse_dynamics(c.robot, c.q, c.qd, c.qdd), c.tau(), c.scale)


@pytest.mark.parametrize("arm", CASES)
@given(data=st.data())
def test_second_derivatives_of_D_by_hand(arm: str, data) -> None:  # noqa: ANN001
    c = data.draw(CASES[arm])
    _check(f"{arm}: d2D", mass_matrix_second_derivatives(c.robot, c.q), c.d2D(), c.inertia)


@pytest.mark.parametrize("arm", CASES)
@given(data=st.data())
def test_our_route_gives_the_hand_dtau(arm: str, data) -> None:  # noqa: ANN001
    c = data.draw(CASES[arm])
    dq, dqd = _ours(c.robot, c.q, c.qd, c.qdd)
    _check(f"{arm}: dtau/dq (lecture's route)", dq, c.dtau_dq(c.qdd), c.scale)
    _check(f"{arm}: dtau/dqd (lecture's route)", dqd, c.dtau_dqd(), c.scale)
    # The terms alone: ∂g/∂q, and ∂(C q̇)/∂q = ∂τ/∂q at q̈ = 0 minus ∂g/∂q, by hand.
    _check(f"{arm}: dg/dq", mtr_dyn.gravity_derivatives(c.robot, c.q), c.dg_dq(), c.scale)
    dc_hand = c.dtau_dq(np.zeros(2)) - c.dg_dq()
    _check(f"{arm}: d(Cqd)/dq", coriolis_force_derivatives(c.robot, c.q, c.qd), dc_hand, c.scale)


@pytest.mark.parametrize("arm", CASES)
@given(data=st.data())
def test_inverse_dynamics_derivatives_by_hand(arm: str, data) -> None:  # noqa: ANN001
    _has("inverse_dynamics_derivatives")
    c = data.draw(CASES[arm])
    dq, dqd = mtr_dyn.inverse_dynamics_derivatives(c.robot, c.q, c.qd, c.qdd)
    _check(f"{arm}: inverse_dynamics_derivatives dq", dq, c.dtau_dq(c.qdd), c.scale)
    _check(f"{arm}: inverse_dynamics_derivatives dqd", dqd, c.dtau_dqd(), c.scale)


@pytest.mark.parametrize("arm", CASES)
@given(data=st.data())
def test_forward_dynamics_derivatives_by_hand(arm: str, data) -> None:  # noqa: ANN001
    _has("forward_dynamics_derivatives")
    c = data.draw(CASES[arm])
    tau = c.tau()  # so that the forward q̈ is the drawn one
    _, dq, dqd, dtau = c.forward(tau)
    ours = mtr_dyn.forward_dynamics_derivatives(c.robot, c.q, c.qd, tau)
    Dn = float(np.linalg.norm(np.linalg.inv(c.D())))  # scale of D⁻¹ (1/kg m²)
    # A solve with D turns relative errors ε of its inputs into κ(D) ε.
    tol = RTOL * float(np.linalg.cond(c.D()))
    for name, got, hand in zip(("dq", "dqd", "dtau"), ours, (dq, dqd, dtau), strict=True):
        floor = Dn * (c.scale if name != "dtau" else 1.0)
        _check(f"{arm}: forward_dynamics_derivatives {name}", got, hand, floor, tol)


# ---------------------------------------------------------------- Cartesian PP --
@st.composite
def _pp(draw: st.DrawFn) -> tuple:
    m1, m2 = draw(bounded(1e-2, 1e2)), draw(bounded(1e-2, 1e2))
    q = np.array([draw(bounded(0.0, 1.0)), draw(bounded(-0.5, 0.5))])
    qd = np.array([draw(bounded(-2.0, 2.0)), draw(bounded(-2.0, 2.0))])
    qdd = np.array([draw(bounded(-5.0, 5.0)), draw(bounded(-5.0, 5.0))])
    return textbook.cartesian_pp(m1, m2, g=draw(bounded(1.0, 20.0))), m1, m2, q, qd, qdd


@given(_pp())
def test_cartesian_pp_derivatives_are_exact_zeros(case: tuple) -> None:
    """Constant D and φ: ∂τ/∂q = ∂τ/∂q̇ = 0 exactly, not merely small."""
    robot, _, _, q, qd, qdd = case
    assert not np.any(mass_matrix_second_derivatives(robot, q))
    for part in _ours(robot, q, qd, qdd):
        assert not np.any(part)


@given(_pp())
def test_cartesian_pp_forward_derivatives(case: tuple) -> None:
    """∂q̈/∂q = ∂q̈/∂q̇ = 0 and ∂q̈/∂τ = D⁻¹ = diag(1/(m1 + m2), 1/m2)."""
    _has("forward_dynamics_derivatives")
    robot, m1, m2, q, qd, qdd = case
    tau = dyn.inverse_dynamics(robot, q, qd, qdd)
    dq, dqd, dtau = mtr_dyn.forward_dynamics_derivatives(robot, q, qd, tau)
    dq_id, dqd_id = mtr_dyn.inverse_dynamics_derivatives(robot, q, qd, qdd)
    assert not np.any(dq) and not np.any(dqd) and not np.any(dq_id) and not np.any(dqd_id)
    _check("cartesian PP: dqdd/dtau", dtau, np.diag([1 / (m1 + m2), 1 / m2]), 0.0)
