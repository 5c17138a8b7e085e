"""Small hand-built models with ball joints (no URDF has them), shared by the tests."""

from __future__ import annotations

import numpy as np

from mtr_dyn.model.robot import Body, Joint, Robot, transform
from mtr_dyn.model.rotations import matrix_from_rpy


def _inertia(rng: np.random.Generator) -> np.ndarray:
    """A valid rotational inertia about the com: R diag(m(s_y+s_z), ...) Rᵀ."""
    m = float(rng.uniform(0.5, 3.0))
    s = rng.uniform(1e-3, 0.05, 3)
    R = matrix_from_rpy(rng.uniform(-np.pi, np.pi, 3))
    moments = m * np.array([s[1] + s[2], s[0] + s[2], s[0] + s[1]])
    return m, R @ np.diag(moments) @ R.T


def ball_tree(
    seed: int = 0,
    kinds: tuple[str, ...] = ("ball", "revolute", "ball", "prismatic"),
    parents: tuple[int, ...] | None = None,
    floating_base: bool = False,
) -> Robot:
    """A random tree: joint j (kind ``kinds[j]``) hangs body j + 1 from ``parents[j]``
    (default: drawn, in depth-first order)."""
    rng = np.random.default_rng(seed)
    n = len(kinds)
    if parents is None:
        # Depth-first order (each body hangs from the path root..previous body), as
        # Pinocchio's algorithms need: a subtree's v entries are then contiguous.
        path, drawn = [0], []
        for j in range(n):
            parent = path[int(rng.integers(0, len(path)))]
            path = path[: path.index(parent) + 1] + [j + 1]
            drawn.append(parent)
        parents = tuple(drawn)
    bodies = []
    for i in range(n + 1):
        m, inertia = _inertia(rng)
        bodies.append(Body(f"body{i}", m, rng.uniform(-0.3, 0.3, 3), inertia))
    joints = []
    for j, kind in enumerate(kinds):
        P = transform(matrix_from_rpy(rng.uniform(-np.pi, np.pi, 3)), rng.uniform(-0.5, 0.5, 3))
        axis = rng.normal(size=3)
        lim = (-np.inf, np.inf) if kind in ("ball", "continuous") else (-1.0, 1.0)
        joints.append(Joint(f"j{j}", kind, parents[j], j + 1, P, axis / np.linalg.norm(axis), *lim))
    return Robot("ball_tree", tuple(bodies), tuple(joints), floating_base=floating_base)
