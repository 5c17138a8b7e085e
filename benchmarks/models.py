"""Benchmark models and states: random serial chains and trees as URDF text, random states."""

from __future__ import annotations

import numpy as np


def _inertial(rng: np.random.Generator) -> str:
    m = rng.uniform(0.5, 3.0)
    d = rng.uniform(0.01, 0.1, 3)
    d = np.minimum(d, 0.9 * (d.sum() - d))  # triangle inequality of principal moments
    Qm, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    inertia = Qm @ np.diag(d) @ Qm.T
    c = rng.uniform(-0.1, 0.1, 3)
    return (
        f'<inertial><origin xyz="{c[0]} {c[1]} {c[2]}"/><mass value="{m}"/>'
        f'<inertia ixx="{inertia[0, 0]}" ixy="{inertia[0, 1]}" ixz="{inertia[0, 2]}" '
        f'iyy="{inertia[1, 1]}" iyz="{inertia[1, 2]}" izz="{inertia[2, 2]}"/></inertial>'
    )


def tree_urdf(parents: list[int], rng: np.random.Generator, name: str = "tree") -> str:
    """A tree of continuous joints: link i (1-based) hangs on link ``parents[i - 1]``,
    with random axes, placements and inertias (link 0 is the fixed root)."""
    parts = [f'<robot name="{name}">', f'<link name="l0">{_inertial(rng)}</link>']
    for i, p in enumerate(parents, start=1):
        if not 0 <= p < i:
            raise ValueError(f"link {i}: parent {p} is not an earlier link")
        ax = rng.normal(size=3)
        ax /= np.linalg.norm(ax)
        xyz = rng.uniform(-0.3, 0.3, 3)
        rpy = rng.uniform(-np.pi, np.pi, 3)
        parts.append(f'<link name="l{i}">{_inertial(rng)}</link>')
        parts.append(
            f'<joint name="j{i}" type="continuous"><parent link="l{p}"/>'
            f'<child link="l{i}"/><origin xyz="{xyz[0]} {xyz[1]} {xyz[2]}" '
            f'rpy="{rpy[0]} {rpy[1]} {rpy[2]}"/><axis xyz="{ax[0]} {ax[1]} {ax[2]}"/></joint>'
        )
    parts.append("</robot>")
    return "\n".join(parts)


def chain_urdf(n: int, rng: np.random.Generator) -> str:
    """A serial chain of n continuous joints with random axes, offsets and inertias."""
    return tree_urdf(list(range(n)), rng, "chain")


def branched_parents(n: int, branches: int = 4) -> list[int]:
    """``branches`` serial branches on the root, n joints in all (lengths differ by ≤ 1)."""
    parents: list[int] = []
    tips = [0] * branches
    for i in range(1, n + 1):
        b = (i - 1) % branches
        parents.append(tips[b])
        tips[b] = i
    return parents


def random_states(robot, B: int, rng: np.random.Generator):
    """q within ±π on each joint (or the joint limits), unit base quaternion, v, a ~ N(0, 1)."""
    q = np.empty((B, robot.nq))
    off = robot.base_nq
    for j, joint in enumerate(robot.joints):
        lo = max(joint.lower, -np.pi)
        hi = min(joint.upper, np.pi)
        q[:, off + j] = rng.uniform(lo, hi, B)
    if robot.floating_base:
        q[:, 0:3] = rng.normal(size=(B, 3))
        quat = rng.normal(size=(B, 4))
        q[:, 3:7] = quat / np.linalg.norm(quat, axis=1, keepdims=True)
    return q, rng.normal(size=(B, robot.nv)), rng.normal(size=(B, robot.nv))
