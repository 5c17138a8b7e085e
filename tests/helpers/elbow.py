"""The lecture's planar elbow ("Planar Elbow": D, the Christoffel symbols c_ijk, P, φ, C)
in closed form, with its slips corrected as ERRATA.md says (5: ``−l_c1 sin q1``; 6: gravity
along −y of the plane of motion), and the strategies that draw its parameters and states.
Index convention: the lecture's ``c_ijk`` (1-based) is ``c[i-1, j-1, k-1]``."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import strategies as st

from mtr_dyn.io import textbook


def bounded(lo: float, hi: float) -> st.SearchStrategy[float]:
    return st.floats(lo, hi, allow_nan=False, allow_infinity=False)


G_RANGE = bounded(1.0, 20.0)  # m/s², any planet
ANGLES = bounded(-math.pi, math.pi)
RATES = bounded(-2.0, 2.0)


class Elbow:
    """Drawn planar-elbow parameters and the lecture's closed forms at (q, q̇)."""

    def __init__(self, draw: st.DrawFn) -> None:
        self.l1, self.l2 = draw(bounded(0.1, 2.0)), draw(bounded(0.1, 2.0))
        self.lc1 = draw(bounded(0.0, 1.0)) * self.l1
        self.lc2 = draw(bounded(0.0, 1.0)) * self.l2
        self.m1, self.m2 = draw(bounded(1e-2, 1e2)), draw(bounded(1e-2, 1e2))
        # I_i about the z axis through the com: a rod of length l_i, up to twice that.
        self.I1 = draw(bounded(0.01, 2.0)) * self.m1 * self.l1**2 / 12
        self.I2 = draw(bounded(0.01, 2.0)) * self.m2 * self.l2**2 / 12
        self.g = draw(G_RANGE)
        self.q = np.array([draw(ANGLES), draw(ANGLES)])
        self.qd = np.array([draw(RATES), draw(RATES)])
        self.qdd = np.array([draw(bounded(-5.0, 5.0)), draw(bounded(-5.0, 5.0))])

    def robot(self):  # noqa: ANN201 - mtr_dyn.model.robot.Robot
        return textbook.planar_elbow(
            self.l1, self.l2, self.lc1, self.lc2, self.m1, self.m2, self.I1, self.I2, g=self.g
        )

    @property
    def h(self) -> float:
        return -self.m2 * self.l1 * self.lc2 * math.sin(self.q[1])

    def D(self) -> np.ndarray:
        m1, m2, l1, lc1, lc2 = self.m1, self.m2, self.l1, self.lc1, self.lc2
        I1, I2 = self.I1, self.I2
        c2 = math.cos(self.q[1])
        d11 = m1 * lc1**2 + m2 * (l1**2 + lc2**2 + 2 * l1 * lc2 * c2) + I1 + I2
        d12 = m2 * (lc2**2 + l1 * lc2 * c2) + I2
        d22 = m2 * lc2**2 + I2
        return np.array([[d11, d12], [d12, d22]])

    def christoffel(self) -> np.ndarray:
        """c[i-1, j-1, k-1] = the lecture's c_ijk."""
        h = self.h
        c = np.zeros((2, 2, 2))
        c[0, 0, 0] = 0.0  # c111
        c[0, 1, 0] = c[1, 0, 0] = h  # c121 = c211
        c[1, 1, 0] = h  # c221
        c[0, 0, 1] = -h  # c112
        c[0, 1, 1] = c[1, 0, 1] = 0.0  # c122 = c212
        c[1, 1, 1] = 0.0  # c222
        return c

    def C(self) -> np.ndarray:
        h, (qd1, qd2) = self.h, self.qd
        return np.array([[h * qd2, h * qd2 + h * qd1], [-h * qd1, 0.0]])

    def P(self) -> float:
        s1, s12 = math.sin(self.q[0]), math.sin(self.q[0] + self.q[1])
        a = (self.m1 * self.lc1 + self.m2 * self.l1) * self.g
        return a * s1 + self.m2 * self.lc2 * self.g * s12

    def phi(self) -> np.ndarray:
        c1, c12 = math.cos(self.q[0]), math.cos(self.q[0] + self.q[1])
        a = (self.m1 * self.lc1 + self.m2 * self.l1) * self.g
        b = self.m2 * self.lc2 * self.g
        return np.array([a * c1 + b * c12, b * c12])

    def tau(self) -> np.ndarray:
        """The lecture's two equations of motion."""
        (d11, d12), (d21, d22) = self.D()
        c = self.christoffel()
        (qd1, qd2), (qdd1, qdd2) = self.qd, self.qdd
        phi1, phi2 = self.phi()
        tau1 = (
            d11 * qdd1 + d12 * qdd2 + c[0, 1, 0] * qd1 * qd2 + c[1, 0, 0] * qd2 * qd1
            + c[1, 1, 0] * qd2**2 + phi1
        )
        tau2 = d21 * qdd1 + d22 * qdd2 + c[0, 0, 1] * qd1**2 + phi2
        return np.array([tau1, tau2])

    # Scales of the summed terms (floors of the relative errors).
    @property
    def inertia_scale(self) -> float:
        return (self.m1 + self.m2) * (self.l1 + self.l2) ** 2 + self.I1 + self.I2

    @property
    def force_scale(self) -> float:
        L = self.l1 + self.l2
        return (self.m1 + self.m2) * L * self.g + self.inertia_scale * (5.0 + 4.0)


@st.composite
def elbows(draw: st.DrawFn) -> Elbow:
    return Elbow(draw)
