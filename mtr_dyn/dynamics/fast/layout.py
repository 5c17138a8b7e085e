"""The compiled layout of a robot: the frozen model as flat arrays for the kernels.

The bottom of :mod:`mtr_dyn.dynamics.fast`: it imports only :mod:`mtr_dyn.model`; the
formula modules (:mod:`mtr_dyn.dynamics.composite_inertia`,
:mod:`mtr_dyn.dynamics.rnea_derivatives`, :mod:`mtr_dyn.dynamics.fast.rnea_path`, ...)
and the kernels read it, and :mod:`mtr_dyn.dynamics.fast.dispatch` (the choice between
numpy and the kernels) sits on top of them.
"""

from __future__ import annotations

import weakref
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from mtr_dyn.model.robot import Robot

Array = NDArray[np.float64]


@dataclass(frozen=True)
class _Packed:
    """The frozen model as flat C-contiguous arrays for the kernels (int64, float64).

    Joint j: ``jC[j] = (P_R, P_R K, P_R K²)`` with ``K = [axis_j]×`` and P the
    placement, ``jp[j] = P_p``, ``jPa[j] = P_R axis_j``. ``sup[b, :nsup[b]]``: the v
    indices of body b's support, increasing, padded with 0.
    """

    floating: bool
    jpar: Array
    jrev: Array
    jC: Array
    jp: Array
    jPa: Array
    jaxis: Array
    mass: Array
    com: Array
    inertia: Array
    sup: Array
    nsup: Array
    col_rev: Array
    col_body: Array
    armature: Array
    gravity: Array

    @property
    def tree(self) -> tuple:
        """The arguments both kernels take, in their order (``floating`` … ``col_rev``)."""
        return (
            self.floating,
            self.jpar,
            self.jrev,
            self.jC,
            self.jp,
            self.jPa,
            self.jaxis,
            self.mass,
            self.com,
            self.inertia,
            self.sup,
            self.nsup,
            self.col_rev,
        )


_PACKS: dict[int, tuple[weakref.ref[Robot], _Packed]] = {}


def packed(robot: Robot) -> _Packed:
    """The kernels' arrays of ``robot``, built once and dropped when the model is collected.

    ``Robot`` holds numpy arrays, so it is not hashable (no WeakKeyDictionary): the
    cache is keyed by ``id`` with a weak reference to check identity, and a
    finalizer removes the entry when the model dies.
    """
    key = id(robot)
    hit = _PACKS.get(key)
    if hit is not None and hit[0]() is robot:
        return hit[1]
    nj = robot.n_joints
    jC = np.zeros((nj, 3, 3, 3))
    jp = np.zeros((nj, 3))
    jPa = np.zeros((nj, 3))
    for j, joint in enumerate(robot.joints):
        PR, a = joint.placement[:3, :3], joint.axis
        K = np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])
        jC[j] = (PR, PR @ K, PR @ K @ K)
        jp[j] = joint.placement[:3, 3]
        jPa[j] = PR @ a
    sup, nsup = _padded_supports(robot)
    rev = ([0] * 3 + [1] * 3 if robot.floating_base else []) + [
        int(j.is_revolute) for j in robot.joints
    ]
    pk = _Packed(
        floating=bool(robot.floating_base),
        jpar=np.array([j.parent for j in robot.joints], dtype=np.int64),
        jrev=np.array([int(j.is_revolute) for j in robot.joints], dtype=np.int64),
        jC=jC,
        jp=jp,
        jPa=jPa,
        jaxis=np.array([j.axis for j in robot.joints], dtype=float).reshape(nj, 3),
        mass=np.array([b.mass for b in robot.bodies], dtype=float),
        com=np.stack([b.com for b in robot.bodies]).astype(float),
        inertia=np.stack([b.inertia for b in robot.bodies]).astype(float),
        sup=sup,
        nsup=nsup,
        col_rev=np.array(rev, dtype=np.int64).reshape(robot.nv),
        col_body=np.array([0] * robot.base_nv + [j.parent for j in robot.joints], dtype=np.int64),
        armature=np.array(robot.armature, dtype=float),
        gravity=np.array(robot.gravity, dtype=float),
    )
    _PACKS[key] = (weakref.ref(robot), pk)
    weakref.finalize(robot, _PACKS.pop, key, None)
    return pk


def _padded_supports(robot: Robot) -> tuple[Array, Array]:
    """``sup`` (nb, max support) int64, body b's support v indices first (increasing), and ``nsup``.

    Row b is its parent's row plus its own joint's column (row copies: O(nb · depth)
    in C, no Python loop over columns). The array is inherently nb × depth: 32 MB
    for a 2,000-link chain, 800 MB for a 10,000-link chain.
    """
    nb, base = len(robot.bodies), robot.base_nv
    nsup = np.full(nb, base, dtype=np.int64)
    for joint in robot.joints:
        nsup[joint.child] = nsup[joint.parent] + 1
    sup = np.zeros((nb, max(int(nsup.max()), 1)), dtype=np.int64)
    sup[0, :base] = np.arange(base)
    for joint in robot.joints:
        b, n = joint.child, nsup[joint.parent]
        sup[b, :n] = sup[joint.parent, :n]
        sup[b, n] = base + b - 1
    return sup, nsup
