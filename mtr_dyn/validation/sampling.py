"""Seeded states: per-robot seeds, and (q, v, a) within the joint limits."""

from __future__ import annotations

import math
import zlib

import numpy as np

from mtr_dyn.model.robot import Robot

# Sampling ranges: base position (m), velocities (rad/s, m/s), accelerations.
BASE_POSITION_RANGE = 1.0
VELOCITY_RANGE = 1.0
ACCELERATION_RANGE = 1.0


def robot_seed(seed: int, name: str) -> int:
    """Per-robot seed: the run's seed mixed with a stable hash of the robot name, so
    that a robot's states do not depend on which other robots run or in what order."""
    return int(np.random.SeedSequence([seed, zlib.crc32(name.encode())]).generate_state(1)[0])


def sample_states(robot: Robot, n: int, seed: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``n`` states (q, v, a) within joint limits; uniform unit quaternions (x, y, z, w)
    for a floating base and for ball joints."""
    rng = np.random.default_rng(seed)
    q = np.empty((n, robot.nq))
    if robot.floating_base:
        q[:, 0:3] = rng.uniform(-BASE_POSITION_RANGE, BASE_POSITION_RANGE, (n, 3))
        quat = rng.normal(size=(n, 4))
        q[:, 3:7] = quat / np.linalg.norm(quat, axis=1, keepdims=True)
    for j, joint in enumerate(robot.joints):
        i = robot.q_index(j)
        if joint.kind == "ball":
            quat = rng.normal(size=(n, 4))
            q[:, i : i + 4] = quat / np.linalg.norm(quat, axis=1, keepdims=True)
            continue
        lo = joint.lower if math.isfinite(joint.lower) else -math.pi
        hi = joint.upper if math.isfinite(joint.upper) else math.pi
        q[:, i] = rng.uniform(lo, hi, n)
    v = rng.uniform(-VELOCITY_RANGE, VELOCITY_RANGE, (n, robot.nv))
    a = rng.uniform(-ACCELERATION_RANGE, ACCELERATION_RANGE, (n, robot.nv))
    return q, v, a
