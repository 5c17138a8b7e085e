"""The kernels' parts of a robot's one compiled layout: the packed model, the index tree,
the composite-body constants and the single-state entry.

The layout object and its one cache are :mod:`mtr_dyn.compiled.layout` (its docstring
says why the mechanism sits on this floor). This module registers these parts on it;
each is built on first use of ``layout(robot).<part>``:

* ``packed`` (:class:`Packed`, 1-dof joints only: the compiled kernels' model): the
  model as ONE float64 buffer ``fb`` (rows of 3) and ONE int64 buffer ``ib`` (a header
  of sizes and offsets, :data:`HEADER`, then the int arrays), and every array a kernel
  takes as a *view* of them (joint constants ``jC``, ``jp``, ``jPa``, ``jaxis``; masses,
  coms, inertias, armature, gravity; the padded supports ``sup``/``nsup``; the column
  kinds and carriers; the composite masses and ratios; each column's ancestor columns
  for the tree Cholesky). The kernels that take few arguments (Newton-Euler, the
  single-state entries, C(q, q̇)) take ``(fb, ib)`` and cut the same views inside the
  compiled code (numba types each argument at every call, ~0.1 µs each); the others
  take the views. One packing, so every kernel reads the same numbers from the same
  memory;
* ``tree`` (:class:`Tree`): parent, carrier and "before" bodies of every column, the
  support pattern and the pairs of it (numpy index arrays; any joints);
* ``composites`` (:class:`Composites`): the model-fixed part of the composite-body pass
  (subtree masses, combination weights and reduced masses, the (i, j) pairs);
* ``single`` (:class:`SingleState`): what the single-state entries check per call.

Floors: this module imports only :mod:`mtr_dyn.model` and the layout mechanism; the
formula modules and the kernels' callers import it, and
:mod:`mtr_dyn.dynamics.fast.dispatch` sits above them.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np
from numpy.typing import NDArray

from mtr_dyn.compiled.layout import LAYOUTS, Layout, layout
from mtr_dyn.compiled.numba_switch import numba_available
from mtr_dyn.model.robot import Robot
from mtr_dyn.model.state import QUATERNION_NORM_TOL, quaternion_blocks

Array = NDArray[np.float64]
IntArray = NDArray[np.int64]

#: Bytes of work arrays per pass of a numpy loop (the numpy path's groups, the composite
#: pass): a chunk that would need more is evaluated in slices of states (only large
#: models). 256 MiB keeps a pass well inside the memory of a laptop.
WORK_BYTES_MAX = 256 << 20

__all__ = [
    "HEADER",
    "LAYOUTS",
    "Composites",
    "Layout",
    "Packed",
    "SingleState",
    "Tree",
    "composites",
    "layout",
    "packed",
    "padded_supports",
    "tree",
]

#: Entries of ``ib`` before its int arrays: floating, nj, nb, nv, nq, smax; the first
#: row in ``fb`` of jC, jp, jPa, jaxis, com, inertia, gravity, and of the scalars (mass,
#: armature, tolerance, composite masses, weights, reduced masses: ``fb``'s rows read
#: flat); the start in ``ib`` of jpar, jrev, nsup, col_rev, col_body, quaternion starts,
#: sup; the number of quaternions; the start in ``ib`` of the tree's parent, carrier,
#: before, and of each column's ancestor count ``ncs`` and list ``colsup`` (nv, smax).
#: The compiled code reads these positions as literals (kernels/common.py
#: ``model_views``, kernels/single.py, kernels/rnea.py).
HEADER = 27


# ----------------------------------------------------------------- tree ---
@dataclass(frozen=True)
class Tree:
    """Per-robot index arrays (any joints).

    Attributes:
        parent: (nb,) parent body (-1 for the root).
        carrier: (nv,) ``β k``: the body that carries column k (its joint's child;
            the root for base columns).
        before: (nv,) ``λ``: the body before column k's joint (-1: the world).
        support: (nb, nv) ``support[b, l]``: column l moves body b (l ∈ supp b; the
            base's six columns move every body).
        pair_body, pair_col: (P,) every (body b, column l) with l in supp b.
        moves_axis: (nv, nv) ``[l, k]``: axis k is beyond l (l ∈ supp β k).
        revolute: (nv,) True where the column rotates.
    """

    parent: Array
    carrier: Array
    before: Array
    support: Array
    pair_body: Array
    pair_col: Array
    moves_axis: Array
    revolute: Array


def _build_tree(lay: Layout) -> Tree:
    """:class:`Tree`: the index arrays of the robot's tree."""
    robot = lay.robot
    n, nb, off = robot.nv, len(robot.bodies), robot.base_nv
    parent = np.array([-1] + [j.parent for j in robot.joints], dtype=np.intp)
    carrier = np.zeros(n, dtype=np.intp)
    before = np.full(n, -1, dtype=np.intp)
    revolute = np.zeros(n, dtype=bool)
    revolute[3:off] = True
    for d, j in enumerate(robot.dof_joint()):
        joint = robot.joints[j]
        carrier[off + d] = joint.child
        before[off + d] = joint.parent
        revolute[off + d] = joint.is_revolute
    support = np.zeros((nb, n), dtype=bool)
    support[:, :off] = True
    for b in range(nb):
        support[b, list(robot.support_dofs(b))] = True
    pair_body, pair_col = np.nonzero(support)
    moves_axis = support[carrier].T  # [l, k] = support[carrier[k], l]
    return Tree(parent, carrier, before, support, pair_body, pair_col, moves_axis, revolute)


# ----------------------------------------------------------- composites ---
@dataclass(frozen=True)
class Composites:
    """The model-fixed part of the composite-body pass and its pair lists
    (:mod:`mtr_dyn.dynamics.composite_inertia`).

    Attributes:
        mass: (nb,) mass of the subtree of each body (kg).
        weight: (nb,) ``M_b / (M_p + M_b)`` when body b joins its parent p (bodies from
            the last to the first; ``M_p``: what p holds before b joins), 0 if massless.
        reduced: (nb,) ``M_p M_b / (M_p + M_b)`` (kg), 0 if massless.
        pair_i, pair_j: (P,) every (i, j) with i ≤ j and i on the root path of β_j.
        max_states: states per numpy pass that keep its work arrays (about ten
            (B, P, 3) arrays) within ``WORK_BYTES_MAX``.
    """

    mass: Array
    weight: Array
    reduced: Array
    pair_i: Array
    pair_j: Array
    max_states: int


def _build_composites(lay: Layout) -> Composites:
    """:class:`Composites` of the robot."""
    robot, tr = lay.robot, lay.tree
    nb = len(robot.bodies)
    held = np.array([b.mass for b in robot.bodies], dtype=float)
    weight = np.zeros(nb)
    reduced = np.zeros(nb)
    for b in range(nb - 1, 0, -1):  # children have larger indices than their parents
        p = tr.parent[b]
        total = held[p] + held[b]
        if total > 0.0:
            weight[b] = held[b] / total
            reduced[b] = held[p] * held[b] / total
        held[p] = total
    i, j = np.nonzero(tr.moves_axis & np.triu(np.ones((robot.nv,) * 2, dtype=bool)))
    work = 8 * (10 * 3 * i.size + 2 * robot.nv**2 + 30 * nb)  # bytes per state
    return Composites(
        held, weight, reduced, i.astype(np.intp), j.astype(np.intp),
        max(1, WORK_BYTES_MAX // work),
    )  # fmt: skip


# --------------------------------------------------------------- packed ---
@dataclass(frozen=True)
class Packed:
    """The frozen model as the compiled kernels read it: two buffers and views of them.

    Joint j: ``jC[j] = (P_R, P_R K, P_R K²)`` with ``K = [axis_j]×`` and P the
    placement, ``jp[j] = P_p``, ``jPa[j] = P_R axis_j``. ``sup[b, :nsup[b]]``: the v
    indices of body b's support, increasing, padded with 0. ``colsup[k, :ncs[k]]``: the
    ancestor columns of column k, increasing, ending with k. ``mc``, ``wgt``, ``mu``:
    :class:`Composites`'s mass, weight and reduced. Every array is a view of ``fb``
    (float64, (rows, 3)) or ``ib`` (int64; layout :data:`HEADER`); ``gravity`` is
    writable (numba compiles read-only arrays as another type).
    """

    fb: Array
    ib: IntArray
    floating: bool
    jpar: IntArray
    jrev: IntArray
    jC: Array
    jp: Array
    jPa: Array
    jaxis: Array
    mass: Array
    com: Array
    inertia: Array
    sup: IntArray
    nsup: IntArray
    col_rev: IntArray
    col_body: IntArray
    armature: Array
    gravity: Array
    parent: IntArray
    carrier: IntArray
    before: IntArray
    mc: Array
    wgt: Array
    mu: Array
    ncs: IntArray
    colsup: IntArray

    @cached_property
    def model_args(self) -> tuple:
        """The model arguments of the per-body kernels (kernels/literal.py), in their
        order (``floating`` … ``col_rev``; one tuple, built once)."""
        return (
            self.floating, self.jpar, self.jrev, self.jC, self.jp, self.jPa, self.jaxis,
            self.mass, self.com, self.inertia, self.sup, self.nsup, self.col_rev,
        )  # fmt: skip

    @cached_property
    def composite_args(self) -> tuple:
        """The model arguments of the composite-body loop (kernels/composite.py), after
        ``q`` and before ``out`` (one tuple, built once: at small B each lookup is a
        visible share of the call)."""
        return (
            self.floating, self.jpar, self.jrev, self.jC, self.jp, self.jPa, self.jaxis,
            self.com, self.inertia, self.parent, self.carrier, self.sup, self.nsup,
            self.col_rev, self.mc, self.wgt, self.mu, self.armature,
        )  # fmt: skip


def padded_supports(robot: Robot) -> tuple[IntArray, IntArray]:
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


def _build_packed(lay: Layout) -> Packed:
    """:class:`Packed`: the kernels' model (1-dof joints and a floating base only)."""
    robot = lay.robot
    if robot.has_ball:
        raise ValueError("the compiled kernels take 1-dof joints only (ball joints: numpy)")
    tr, cp = lay.tree, lay.composites
    nj, nb, nv, off = robot.n_joints, len(robot.bodies), robot.nv, robot.base_nv
    jC = np.zeros((nj, 3, 3, 3))
    jp = np.zeros((nj, 3))
    jPa = np.zeros((nj, 3))
    for j, joint in enumerate(robot.joints):
        PR, a = joint.placement[:3, :3], joint.axis
        K = np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])
        jC[j] = (PR, PR @ K, PR @ K @ K)
        jp[j] = joint.placement[:3, 3]
        jPa[j] = PR @ a
    sup, nsup = padded_supports(robot)
    smax = sup.shape[1]
    rev = ([0] * 3 + [1] * 3 if robot.floating_base else []) + [
        int(j.is_revolute) for j in robot.joints
    ]
    jaxis = np.array([j.axis for j in robot.joints], dtype=float).reshape(nj, 3)
    com = np.stack([b.com for b in robot.bodies]).astype(float)
    inertia = np.stack([b.inertia for b in robot.bodies]).astype(float)
    # Each column's ancestor columns (the tree Cholesky's pattern): base columns form
    # the chain 0, 1, …, 5; column off + j is body j + 1's support, which ends with it.
    ncs = np.empty(nv, dtype=np.int64)
    colsup = np.zeros((nv, smax), dtype=np.int64)
    for k in range(off):
        ncs[k] = k + 1
        colsup[k, : k + 1] = np.arange(k + 1)
    for j in range(nj):
        ncs[off + j] = nsup[j + 1]
        colsup[off + j] = sup[j + 1]
    scalars = np.concatenate(
        [[b.mass for b in robot.bodies], robot.armature, [QUATERNION_NORM_TOL],
         cp.mass, cp.weight, cp.reduced]
    ).astype(float)  # fmt: skip
    scalars = np.concatenate([scalars, np.zeros(-scalars.size % 3)])
    rows = [jC.reshape(9 * nj, 3), jp, jPa, jaxis, com, inertia.reshape(3 * nb, 3),
            np.array(robot.gravity, dtype=float).reshape(1, 3), scalars.reshape(-1, 3)]  # fmt: skip
    quats = np.array([s for s, _ in quaternion_blocks(robot)], dtype=np.int64)
    jpar = np.array([j.parent for j in robot.joints], dtype=np.int64)
    jrev = np.array([int(j.is_revolute) for j in robot.joints], dtype=np.int64)
    col_rev = np.array(rev, dtype=np.int64).reshape(nv)
    col_body = np.array([0] * off + [j.parent for j in robot.joints], dtype=np.int64)
    ints = [jpar, jrev, nsup, col_rev, col_body, quats, sup, tr.parent, tr.carrier,
            tr.before, ncs, colsup]  # fmt: skip
    f_start = np.cumsum([0] + [len(a) for a in rows])
    i_start = HEADER + np.cumsum([0] + [a.size for a in ints])
    head = [int(robot.floating_base), nj, nb, nv, robot.nq, smax,
            *f_start[:-1], *i_start[:7], quats.size, *i_start[7:12]]  # fmt: skip
    assert len(head) == HEADER
    fb = np.ascontiguousarray(np.concatenate(rows).astype(np.float64))
    ib = np.concatenate([np.array(head, dtype=np.int64)]
                        + [np.ravel(a).astype(np.int64) for a in ints])  # fmt: skip

    def frows(i: int, n: int) -> Array:
        return fb[f_start[i] : f_start[i] + n]

    def ints_(i: int, n: int) -> IntArray:
        return ib[i_start[i] : i_start[i] + n]

    flat = fb[f_start[7] :].reshape(-1)  # the scalars, read flat
    s = nb + nv + 1
    return Packed(
        fb=fb,
        ib=ib,
        floating=bool(robot.floating_base),
        jpar=ints_(0, nj),
        jrev=ints_(1, nj),
        jC=frows(0, 9 * nj).reshape(nj, 3, 3, 3),
        jp=frows(1, nj),
        jPa=frows(2, nj),
        jaxis=frows(3, nj),
        mass=flat[:nb],
        com=frows(4, nb),
        inertia=frows(5, 3 * nb).reshape(nb, 3, 3),
        sup=ints_(6, nb * smax).reshape(nb, smax),
        nsup=ints_(2, nb),
        col_rev=ints_(3, nv),
        col_body=ints_(4, nv),
        armature=flat[nb : nb + nv],
        gravity=fb[f_start[6]],
        parent=ints_(7, nb),
        carrier=ints_(8, nv),
        before=ints_(9, nv),
        mc=flat[s : s + nb],
        wgt=flat[s + nb : s + 2 * nb],
        mu=flat[s + 2 * nb : s + 3 * nb],
        ncs=ints_(10, nv),
        colsup=ints_(11, nv * smax).reshape(nv, smax),
    )


# --------------------------------------------------------- single state ---
@dataclass(slots=True)
class SingleState:
    """What the single-state entries (:mod:`mtr_dyn.compiled.single_state`) need per
    call; the shapes are kept as tuples so a call builds none.

    ``usable``: numba imports and the robot has no ball joint (else the entries always
    answer None); ``fb``, ``ib``: :class:`Packed`'s buffers (empty when not usable);
    ``frames``: per link name, its body and (4, 3) placement, filled on first use.
    """

    usable: bool
    q_shape: tuple[int]
    v_shape: tuple[int]
    D_shape: tuple[int, int]
    J_shape: tuple[int, int]
    fb: Array
    ib: IntArray
    frames: dict[str, tuple[int, Array]] = field(default_factory=dict)


def _build_single(lay: Layout) -> SingleState:
    """:class:`SingleState` of the robot."""
    robot = lay.robot
    usable = not robot.has_ball and numba_available()
    if usable:
        fb, ib = lay.packed.fb, lay.packed.ib
    else:
        fb, ib = np.zeros((0, 3)), np.zeros(0, dtype=np.int64)
    nq, nv = robot.nq, robot.nv
    return SingleState(usable, (nq,), (nv,), (nv, nv), (6, nv), fb, ib)


# ---------------------------------------------------- parts, accessors ---
Layout.part("tree", _build_tree)
Layout.part("composites", _build_composites)
Layout.part("packed", _build_packed)
Layout.part("single", _build_single)


def tree(robot: Robot) -> Tree:
    """``layout(robot).tree`` (typed)."""
    return layout(robot).tree


def composites(robot: Robot) -> Composites:
    """``layout(robot).composites`` (typed)."""
    return layout(robot).composites


def packed(robot: Robot) -> Packed:
    """``layout(robot).packed`` (typed; 1-dof joints only)."""
    return layout(robot).packed
