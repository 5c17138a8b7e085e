"""Live (the numpy path): how the numpy path of :mod:`mtr_dyn.dynamics.fast.dispatch` groups
bodies: its plan, built in O(n log n).

A group is a set of bodies whose stacked com Jacobians ``U`` are evaluated together
over the union of their supports (one batched ``Uᵀ (M U)`` per group). Fewer, larger
groups pay fewer numpy calls but multiply more zeros of the support pattern; the
cost model :func:`_group_cost` weighs the two.

The plan starts from one run per branch: the bodies in depth-first order, cut after
every leaf (a run is a path down to its leaf, so its columns are the leaf's
support). Neighbouring runs are then merged greedily while the cost model gains.
Neighbours in depth-first order share the most columns, and for depth-first-ordered
leaves the union of their root paths has ``Σ depth(L_r) − Σ depth(lca(L_r, L_{r+1}))``
entries, so a merge is counted in O(1) and the whole merge is O(G log G) for G runs
(a heap of neighbour pairs). The previous plan compared every pair of groups before
each merge, O(G³): 141 s for a 2,000-link binary tree.
"""

from __future__ import annotations

import heapq

import numpy as np
from numpy.typing import NDArray

from mtr_dyn.model.robot import Robot

Array = NDArray[np.float64]

# Cost model used to group bodies (flop-equivalents per state): a group pays its
# product and element work plus a fixed cost for its numpy calls and scatter.
_GROUP_OVERHEAD = 4000.0

#: Largest support pattern of one group (bodies × columns). The numpy path holds a
#: group's stacked Jacobians densely, so this bounds its work arrays to ~1.5 MB per
#: state per array. Standard robots stay far below (talos: 8 × 16); a long chain
#: (one branch of n bodies and n columns) is cut into pieces instead of an n × n group.
_GROUP_ENTRIES_MAX = 1 << 15


def _group_cost(n_bodies: int, n_cols: int) -> float:
    return 6.0 * n_bodies * n_cols * (n_cols + 12.0) + _GROUP_OVERHEAD


def _runs(robot: Robot) -> tuple[list[list[int]], list[int], list[int]]:
    """The tree in depth-first order cut after every leaf: one run per branch.

    Returns ``(runs, ncols, shared)``: run r is the bodies from the first one not on an
    earlier branch down to leaf ``L_r``; its columns are the support of ``L_r``
    (``ncols[r]`` of them, base columns included). ``shared[r]`` is the number of
    columns runs r and r + 1 have in common: the support of ``lca(L_r, L_{r+1})``,
    which in depth-first order is the parent of run r + 1's first body. So the
    columns of consecutive runs r..s number ``Σ ncols − Σ shared`` (the union of the
    root paths of depth-first-ordered leaves), and merging two neighbours is O(1).
    """
    nb, base = len(robot.bodies), robot.base_nv
    children: list[list[int]] = [[] for _ in range(nb)]
    for joint in robot.joints:
        children[joint.parent].append(joint.child)
    depth = [base] * nb  # columns in the support: base columns plus joints on the path
    runs: list[list[int]] = []
    ncols: list[int] = []
    shared: list[int] = []
    current: list[int] = []
    stack = [0]
    while stack:
        b = stack.pop()
        if b:
            depth[b] = depth[robot.joints[b - 1].parent] + robot.joints[b - 1].nv
        if not current and runs:  # b starts a run: its parent is lca(previous leaf, next leaf)
            shared.append(depth[robot.joints[b - 1].parent] if b else 0)
        if depth[b]:  # a body with an empty support (the fixed root) belongs to no group
            current.append(b)
        if children[b]:
            stack.extend(reversed(children[b]))  # visit children in index order
        elif current:
            _cut(current, depth, runs, ncols, shared)
            current = []
    return runs, ncols, shared


def _cut(
    path: list[int], depth: list[int], runs: list[list[int]], ncols: list[int], shared: list[int]
) -> None:
    """Append a branch as runs of at most :data:`_GROUP_ENTRIES_MAX` bodies × columns.

    A piece ending at body b has the columns of b's support (``depth[b]``); the next
    piece starts at a child of b, so the two share exactly those columns.
    """
    piece: list[int] = []
    for b in path:
        if piece and (len(piece) + 1) * depth[b] > _GROUP_ENTRIES_MAX:
            runs.append(piece)
            ncols.append(depth[piece[-1]])
            shared.append(depth[piece[-1]])
            piece = []
        piece.append(b)
    runs.append(piece)
    ncols.append(depth[piece[-1]])


def _merge_runs(
    sizes: list[int], ncols: list[int], shared: list[int]
) -> tuple[list[tuple[int, int]], int]:
    """Greedy merge of neighbouring runs while the cost model gains; ``(ranges, evaluated)``.

    Repeatedly merges the neighbouring pair with the largest gain
    ``cost(a) + cost(b) − cost(a ∪ b)`` (a heap of the pairs; stale entries are skipped),
    until no pair gains. Neighbours in depth-first order share the most columns, and
    each merge only changes the gains of its two new neighbour pairs, so the work is
    O(G log G) for G runs. Returns the merged ranges ``[first, last]`` of run indices
    and the number of gains evaluated (the work count tested in
    tests/dynamics/fast/test_dispatch.py).
    """
    G = len(sizes)
    nb, nc = list(sizes), list(ncols)  # per range, stored at its first run index
    last = list(range(G))  # last run of the range starting at r
    prev = [r - 1 for r in range(G)]
    nxt = [r + 1 if r + 1 < G else -1 for r in range(G)]
    alive = [True] * G
    stamp = [0] * G  # bumped when the range starting at r changes
    heap: list[tuple[float, int, int, int, int]] = []
    evaluated = 0

    def push(a: int) -> None:
        nonlocal evaluated
        b = nxt[a]
        if a < 0 or b < 0:
            return
        evaluated += 1
        cols = nc[a] + nc[b] - shared[last[a]]
        if (nb[a] + nb[b]) * cols > _GROUP_ENTRIES_MAX:
            return
        merged = _group_cost(nb[a] + nb[b], cols)
        gain = _group_cost(nb[a], nc[a]) + _group_cost(nb[b], nc[b]) - merged
        if gain > 0:
            # Equal gains: the later pair first. The first run holds the root and
            # trunk; merging its small siblings among themselves first leaves one to
            # pair with it (solo8, quadruped: the plan of the all-pairs greedy).
            heapq.heappush(heap, (-gain, -a, b, stamp[a], stamp[b]))

    for r in range(G - 1):
        push(r)
    while heap:
        _, a, b, sa, sb = heapq.heappop(heap)
        a = -a
        if not (alive[a] and alive[b]) or stamp[a] != sa or stamp[b] != sb:
            continue  # a stale pair: one side has merged since
        nc[a] += nc[b] - shared[last[a]]
        nb[a] += nb[b]
        last[a] = last[b]
        alive[b] = False
        nxt[a] = nxt[b]
        if nxt[a] >= 0:
            prev[nxt[a]] = a
        stamp[a] += 1
        push(a)
        if prev[a] >= 0:
            push(prev[a])
    return [(r, last[r]) for r in range(G) if alive[r]], evaluated


def make_groups(robot: Robot) -> list[tuple[list[int], Array]]:
    """Bodies with a nonempty support, one group per branch, neighbours merged greedily.

    A group's columns are the union of its bodies' supports (increasing v indices),
    i.e. of its leaves' supports; its bodies are in depth-first order, so a body's
    parent in the group comes before it.
    """
    runs, ncols, shared = _runs(robot)
    ranges, _ = _merge_runs([len(r) for r in runs], ncols, shared)
    groups = []
    for r0, r1 in ranges:
        bodies = [b for r in range(r0, r1 + 1) for b in runs[r]]
        paths = [_support_array(robot, runs[r][-1]) for r in range(r0, r1 + 1)]
        cols = paths[0] if len(paths) == 1 else np.unique(np.concatenate(paths))
        groups.append((bodies, cols))
    return groups


def _support_array(robot: Robot, b: int) -> Array:
    """v indices of body b's support, increasing (base columns first)."""
    sup = np.asarray(robot.support_dofs(b), dtype=int)
    return np.concatenate([np.arange(robot.base_nv), sup])


def support_rows(robot: Robot, bodies: list[int], cols: Array) -> Array:
    """(nG, nC) 1.0 where column ``cols[i]`` is in the support of body ``bodies[g]``.

    A body's row is its parent's row plus its own joint's column when the parent is in
    the group (row copies, no per-column Python work); otherwise it is built from the
    support.
    """
    row_of = {b: g for g, b in enumerate(bodies)}
    rows = np.zeros((len(bodies), cols.size))
    for g, b in enumerate(bodies):
        parent = robot.joints[b - 1].parent if b else -1
        if parent in row_of:
            rows[g] = rows[row_of[parent]]
            first = robot.v_index(b - 1)  # the columns of body b's own joint (3 for a ball)
            own = np.arange(first, first + robot.joints[b - 1].nv)
            rows[g, np.searchsorted(cols, own)] = 1.0
        else:
            rows[g, np.searchsorted(cols, _support_array(robot, b))] = 1.0
    return rows
