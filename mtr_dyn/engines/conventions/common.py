"""Name-based permutations and joint sizes: what every engine's layout map shares.

Positions are never trusted: every joint is found by its name (:func:`index_by_name`).
A joint takes 1 q and 1 v entry, a ball joint 4 and 3 (:class:`JointSizes`); the free
flyer takes 7 and 6. See :mod:`mtr_dyn.engines.conventions` for the layouts.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

#: Size of the free-flyer block of q (position + quaternion) and of v (linear + angular).
FREE_FLYER_NQ = 7


FREE_FLYER_NV = 6


class ConventionError(ValueError):
    """A layout cannot be mapped (a joint is missing, unsupported or duplicated)."""


def index_by_name(ours: Sequence[str], theirs: Sequence[str]) -> np.ndarray:
    """Indices ``idx`` with ``theirs[idx[k]] == ours[k]``: a permutation by name.

    Positions are never trusted (Pinocchio orders depth-first with siblings sorted by
    name, MuJoCo in URDF file order); every joint is found by its name.

    Raises:
        ConventionError: if a name of ``ours`` is missing from ``theirs`` or repeated.
    """
    pos = {name: i for i, name in enumerate(theirs)}
    if len(pos) != len(theirs):
        raise ConventionError(f"duplicate joint names in {list(theirs)}")
    missing = [n for n in ours if n not in pos]
    if missing:
        raise ConventionError(f"joints {missing} not found; available: {sorted(pos)}")
    return np.array([pos[n] for n in ours], dtype=int)


#: q and v sizes of a ball joint: a unit quaternion, and the angular velocity (child frame).
BALL_NQ = 4


BALL_NV = 3


def _joint_sizes(n_joints: int, ball: Sequence[bool]) -> tuple[list[int], list[int]]:
    """Per joint ``(nq, nv)``: 4 and 3 for a ball joint, 1 and 1 otherwise.

    ``ball`` may be empty: every joint is then a 1-dof joint (the URDF layouts).
    """
    flags = list(ball) if ball else [False] * n_joints
    if len(flags) != n_joints:
        raise ConventionError(f"{len(flags)} ball flags for {n_joints} joints")
    return ([BALL_NQ if b else 1 for b in flags], [BALL_NV if b else 1 for b in flags])


def expand(starts: Sequence[int], sizes: Sequence[int]) -> list[int]:
    """``[s, s+1, …, s+n-1]`` for each ``(s, n)``, concatenated."""
    return [s + i for s, n in zip(starts, sizes, strict=True) for i in range(n)]


class JointSizes:
    """``joint_nq``/``joint_nv`` of a layout with ``joint_names`` and ``ball`` fields."""

    joint_names: tuple[str, ...]
    ball: tuple[bool, ...]

    @property
    def joint_nq(self) -> list[int]:
        """Our q entries per joint (1, or 4 for a ball joint)."""
        return _joint_sizes(len(self.joint_names), self.ball)[0]

    @property
    def joint_nv(self) -> list[int]:
        """Our v entries per joint (1, or 3 for a ball joint)."""
        return _joint_sizes(len(self.joint_names), self.ball)[1]


__all__ = [
    "BALL_NQ",
    "BALL_NV",
    "FREE_FLYER_NQ",
    "FREE_FLYER_NV",
    "ConventionError",
    "index_by_name",
]
