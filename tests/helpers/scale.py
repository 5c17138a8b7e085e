"""The scale of the terms a dynamics quantity is summed from: the floors of ``rel_err``
for random robots (tests/helpers/strategies.py) in the property and engine tests."""

from __future__ import annotations

import math

import numpy as np

from helpers.strategies import S_MAX
from mtr_dyn.kinematics.forward import forward_kinematics
from mtr_dyn.model.robot import Robot


class Scale:
    """Sizes of the terms a quantity is summed from, for the floors of rel_err.

    L (m): the farthest com or joint origin from the root, plus the largest radius
    of gyration of a body (√S_MAX). W (1/s): the size of the rates, joint rates in
    rad/s or m/s (a m/s rate counts as W = rate/L). A likewise for accelerations.
    """

    def __init__(self, robot: Robot, q: np.ndarray, v: np.ndarray, a: np.ndarray) -> None:
        kin = forward_kinematics(robot, q)
        pts = np.concatenate([kin.com[0], kin.o[0], kin.p[0]]) - kin.p[0, 0]
        self.L = float(np.max(np.linalg.norm(pts, axis=1))) + math.sqrt(S_MAX)
        self.M = robot.mass
        self.W = float(np.linalg.norm(v)) * (1.0 + 1.0 / self.L)
        self.A = float(np.linalg.norm(a)) * (1.0 + 1.0 / self.L)
        self.g = float(np.linalg.norm(robot.gravity))

    @property
    def inertia(self) -> float:  # kg m²
        return self.M * self.L**2

    @property
    def force(self) -> float:  # N m: M (L g + L² (q̈ + q̇²))
        return self.M * self.L * self.g + self.inertia * (self.A + self.W**2)
