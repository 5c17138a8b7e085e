"""Robots, states and term scales for the compiled-kernel tests (tests/compiled/kernels/).

The cases: panda (example-robot-data, skipped when it is missing), the PUMA 560 of the
textbook with its motor inertias (a nonzero armature), and a small random tree of
revolute and prismatic joints with a branch, on a fixed and on a floating base.

The scale of a sum of per-body terms (the floor of :func:`helpers.tolerances.rel_err`):
``M L² + Σ tr I`` for an inertia (L: the largest distance from a column origin to a
com, plus 1 m), times ``1 + |q̇|² + |q̈|`` for the forces, plus ``M L |g|`` for gravity.
"""

from __future__ import annotations

import functools

import numpy as np
import pytest

from mtr_dyn.kinematics.forward import forward_kinematics_batch
from mtr_dyn.model.robot import Body, Joint, Robot
from mtr_dyn.model.rotations import matrix_from_rpy
from mtr_dyn.model.state import configuration

#: The case names, for ``pytest.mark.parametrize``.
CASES = ("panda", "puma560", "tree", "tree_floating")

#: Parents of the random tree's bodies 1..7: a chain 0-1-2-3, a branch 1-4-5 and 0-6, 6-7.
TREE_PARENTS = (0, 1, 2, 1, 4, 0, 6)


def random_tree(seed: int, parents: tuple[int, ...] = TREE_PARENTS, floating: bool = False,
                prismatic: float = 0.3) -> Robot:  # fmt: skip
    """A tree whose body c + 1 hangs from ``parents[c]`` by a revolute or (with
    probability ``prismatic``) a prismatic joint; random placements, axes, coms and
    valid inertias (from positive second moments)."""
    rng = np.random.default_rng(seed)

    def body(i: int) -> Body:
        s = rng.uniform(1e-3, 0.05, 3)
        m = float(rng.uniform(0.2, 5.0))
        inertia = m * np.diag([s[1] + s[2], s[0] + s[2], s[0] + s[1]])
        R = matrix_from_rpy(rng.uniform(-np.pi, np.pi, 3))  # principal axes turned
        return Body(f"b{i}", m, rng.uniform(-0.3, 0.3, 3), R @ inertia @ R.T)

    bodies, joints = [body(0)], []
    for c, par in enumerate(parents, start=1):
        P = np.eye(4)
        P[:3, :3] = matrix_from_rpy(rng.uniform(-np.pi, np.pi, 3))
        P[:3, 3] = rng.uniform(-0.5, 0.5, 3)
        axis = rng.normal(size=3)
        kind = "prismatic" if rng.random() < prismatic else "revolute"
        joints.append(Joint(f"j{c}", kind, par, c, P, axis / np.linalg.norm(axis)))
        bodies.append(body(c))
    return Robot("tree", tuple(bodies), tuple(joints), floating_base=floating)


@functools.cache
def _case(name: str) -> Robot:
    if name == "panda":
        from mtr_dyn.io.registry import load

        return load("panda")
    if name == "puma560":
        from mtr_dyn.io.textbook import puma560

        return puma560(motor_inertia=True)
    return random_tree(7, floating=name == "tree_floating")


def case(name: str) -> Robot:
    """The robot of a case (built once); panda is skipped without example-robot-data."""
    if name == "panda":
        pytest.importorskip("example_robot_data")
    return _case(name)


def states(robot: Robot, B: int, seed: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(q, v, a)`` (B, ·): joints uniform in (−π, π), unit base quaternions, rates and
    accelerations standard normal."""
    rng = np.random.default_rng(seed)
    q = np.zeros((B, robot.nq))
    q[:, robot.base_nq :] = rng.uniform(-np.pi, np.pi, (B, robot.n_joints))
    if robot.floating_base:
        q[:, 0:3] = rng.normal(size=(B, 3))
        quat = rng.normal(size=(B, 4))
        q[:, 3:7] = quat / np.linalg.norm(quat, axis=1, keepdims=True)
    q = configuration(robot, q)[0]
    return q, rng.normal(size=(B, robot.nv)), rng.normal(size=(B, robot.nv))


def inertia_scale(robot: Robot, q: np.ndarray) -> float:
    """``M L² + Σ tr I + max armature`` (kg m²), the largest over the batch ``q``."""
    kin = forward_kinematics_batch(robot, q)
    origins = np.concatenate([kin.p[:, :1], kin.o], axis=1)
    L = 1.0 + float(np.abs(kin.com[:, :, None] - origins[:, None]).max())
    tr = sum(float(np.trace(b.inertia)) for b in robot.bodies)
    return robot.mass * L**2 + tr + float(np.max(robot.armature, initial=0.0))


def force_scale(robot: Robot, q: np.ndarray, v: np.ndarray, a: np.ndarray | None = None) -> float:
    """The size of the terms of ``D q̈ + C q̇ + g`` (N m): inertia × (1 + |q̇|² + |q̈|) +
    M L |g| (L as in :func:`inertia_scale`, bounded by its square root over M)."""
    inertia = inertia_scale(robot, q)
    rates = 1.0 + float(np.max(np.sum(v**2, axis=-1)))
    if a is not None:
        rates += float(np.max(np.linalg.norm(a, axis=-1)))
    L = np.sqrt(inertia / max(robot.mass, 1e-12))
    return inertia * rates + robot.mass * L * float(np.linalg.norm(robot.gravity))


# ------------------------------------------------ the planar elbow, by hand --
#: The lecture's planar elbow with unequal links, masses and inertias (so that a swapped
#: index shows): lengths, com distances (m), masses (kg), I_zz about the coms (kg m²).
ELBOW = {"l1": 0.8, "l2": 0.6, "lc1": 0.3, "lc2": 0.25, "m1": 2.0, "m2": 1.5,
         "I1": 0.05, "I2": 0.03}  # fmt: skip


def elbow() -> Robot:
    """:func:`mtr_dyn.io.textbook.planar_elbow` with :data:`ELBOW` (gravity −g along y)."""
    from mtr_dyn.io.textbook import planar_elbow

    return planar_elbow(**ELBOW)


def elbow_terms(q: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(D, C q̇, g)`` of :func:`elbow` by the textbook closed forms (SHV §7.4)."""
    from mtr_dyn.io.textbook import G

    e = ELBOW
    l1, lc1, lc2, m1, m2, I1, I2 = (e[k] for k in ("l1", "lc1", "lc2", "m1", "m2", "I1", "I2"))
    c1, c2, c12, s2 = np.cos(q[0]), np.cos(q[1]), np.cos(q[0] + q[1]), np.sin(q[1])
    d11 = m1 * lc1**2 + m2 * (l1**2 + lc2**2 + 2 * l1 * lc2 * c2) + I1 + I2
    d12 = m2 * (lc2**2 + l1 * lc2 * c2) + I2
    d22 = m2 * lc2**2 + I2
    h = -m2 * l1 * lc2 * s2
    cq = np.array([h * (2 * v[0] * v[1] + v[1] ** 2), -h * v[0] ** 2])
    g = G * np.array([(m1 * lc1 + m2 * l1) * c1 + m2 * lc2 * c12, m2 * lc2 * c12])
    return np.array([[d11, d12], [d12, d22]]), cq, g


# ------------------------------------------------------- numpy references --
def numpy_D(robot: Robot, q: np.ndarray) -> np.ndarray:
    """The lecture's per-body sum ``Σ_b J_bᵀ M_b J_b`` + armature in numpy (B, nv, nv)."""
    from mtr_dyn.dynamics.christoffel_tensor import body_columns, mass_matrix_from_columns

    kin = forward_kinematics_batch(robot, q)
    return mass_matrix_from_columns(robot, body_columns(robot, kin), q.shape[0])


def numpy_tau(robot: Robot, q: np.ndarray, v: np.ndarray | None, a: np.ndarray | None,
              gravity: bool = True) -> np.ndarray:  # fmt: skip
    """``D a + C q̇ + g`` by the numpy Newton-Euler recursion (v or a None: zero)."""
    from mtr_dyn.dynamics.newton_euler import newton_euler_numpy

    zero = np.zeros((q.shape[0], robot.nv))
    return newton_euler_numpy(robot, q, zero if v is None else v, zero if a is None else a,
                              gravity=gravity)  # fmt: skip
