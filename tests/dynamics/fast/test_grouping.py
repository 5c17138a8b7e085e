"""How the numpy path groups bodies (mtr_dyn.dynamics.fast.grouping), checked against
the tree walked by hand from the joints' parents.

* ``_runs``: the branches in depth-first order; every moving body in exactly one run,
  each run a path down to its leaf; ``ncols`` the leaf's support size, ``shared`` the
  support size of the two leaves' lowest common ancestor;
* ``_merge_runs``: a partition of the runs into consecutive ranges; merging never
  increases the total of :func:`_group_cost` (each merge has a positive gain), no merged
  group exceeds ``_GROUP_ENTRIES_MAX`` bodies × columns, and ``Σ ncols − Σ shared`` is
  the true number of columns of a range;
* ``make_groups``: every moving body once; a group's columns are the union of its
  bodies' supports; ``support_rows`` marks exactly each body's support;
* ``_cut``: a long branch is cut into pieces within ``_GROUP_ENTRIES_MAX``.
"""

from __future__ import annotations

import numpy as np
import pytest
from helpers.kernel_cases import CASES, case, random_tree

from mtr_dyn.dynamics.fast import grouping
from mtr_dyn.model.robot import Robot


def _parent(robot: Robot, b: int) -> int:
    return robot.joints[b - 1].parent if b else -1


def _path(robot: Robot, b: int) -> list[int]:
    """The root path of b (root first, b last)."""
    out = [b]
    while out[-1] != 0:
        out.append(_parent(robot, out[-1]))
    return out[::-1]


def _support(robot: Robot, b: int) -> set[int]:
    return set(range(robot.base_nv)) | {robot.base_nv + c - 1 for c in _path(robot, b)[1:]}


def _moving(robot: Robot) -> list[int]:
    return [b for b in range(len(robot.bodies)) if _support(robot, b)]


def _leaves(robot: Robot) -> set[int]:
    parents = {j.parent for j in robot.joints}
    return {b for b in range(len(robot.bodies)) if b not in parents}


TREES = [*CASES, "binary", "chain"]


def _robot(name: str) -> Robot:
    if name == "binary":
        return random_tree(3, parents=tuple((c - 1) // 2 for c in range(1, 32)))
    if name == "chain":
        return random_tree(4, parents=tuple(range(40)))
    return case(name)


@pytest.mark.parametrize("name", TREES)
def test_runs_are_the_branches(name: str) -> None:
    robot = _robot(name)
    runs, ncols, shared = grouping._runs(robot)
    flat = [b for r in runs for b in r]
    assert sorted(flat) == _moving(robot)  # every moving body exactly once
    assert len(shared) == len(runs) - 1
    for r, run in enumerate(runs):
        for a, b in zip(run, run[1:], strict=False):
            assert _parent(robot, b) == a  # a path down
        assert run[-1] in _leaves(robot)
        assert ncols[r] == len(_support(robot, run[-1]))
        if r + 1 < len(runs):
            lca = _support(robot, run[-1]) & _support(robot, runs[r + 1][-1])
            assert shared[r] == len(lca)


@pytest.mark.parametrize("name", TREES)
def test_merge_never_costs_more_and_counts_columns(name: str) -> None:
    robot = _robot(name)
    runs, ncols, shared = grouping._runs(robot)
    ranges, evaluated = grouping._merge_runs([len(r) for r in runs], ncols, shared)
    assert [r for a, b in ranges for r in range(a, b + 1)] == list(range(len(runs)))
    assert evaluated <= 3 * len(runs)
    before = sum(grouping._group_cost(len(r), n) for r, n in zip(runs, ncols, strict=True))
    after = 0.0
    for a, b in ranges:
        bodies = [x for r in range(a, b + 1) for x in runs[r]]
        cols = set().union(*(_support(robot, x) for x in bodies))
        counted = sum(ncols[a : b + 1]) - sum(shared[a:b])
        assert counted == len(cols)
        assert a == b or len(bodies) * len(cols) <= grouping._GROUP_ENTRIES_MAX
        after += grouping._group_cost(len(bodies), len(cols))
    assert after <= before


def test_no_gain_no_merge(monkeypatch: pytest.MonkeyPatch) -> None:
    """With no fixed cost per group, a merge only multiplies more zeros: nothing merges."""
    monkeypatch.setattr(grouping, "_GROUP_OVERHEAD", 0.0)
    robot = _robot("binary")
    runs, ncols, shared = grouping._runs(robot)
    ranges, _ = grouping._merge_runs([len(r) for r in runs], ncols, shared)
    assert ranges == [(r, r) for r in range(len(runs))]


@pytest.mark.parametrize("name", TREES)
def test_groups_cover_every_body_once_with_the_union_of_supports(name: str) -> None:
    robot = _robot(name)
    groups = grouping.make_groups(robot)
    assert sorted(b for bodies, _ in groups for b in bodies) == _moving(robot)
    for bodies, cols in groups:
        union = set().union(*(_support(robot, b) for b in bodies))
        assert cols.tolist() == sorted(union)
        rows = grouping.support_rows(robot, bodies, cols)
        for g, b in enumerate(bodies):
            assert {int(c) for c, x in zip(cols, rows[g], strict=True) if x == 1.0} == (
                _support(robot, b)
            )
        assert set(np.unique(rows)) <= {0.0, 1.0}


def test_long_branch_is_cut_within_the_entry_limit(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(grouping, "_GROUP_ENTRIES_MAX", 200)
    robot = _robot("chain")
    runs, ncols, shared = grouping._runs(robot)
    assert len(runs) > 1
    for run, n in zip(runs, ncols, strict=True):
        assert len(run) * n <= 200 or len(run) == 1
    # Consecutive pieces of one branch share the support of the earlier piece's end.
    for r in range(len(runs) - 1):
        assert shared[r] == ncols[r]
    for bodies, _ in grouping.make_groups(robot):
        assert len(bodies) * len(_support(robot, bodies[-1])) <= 200
