"""The numpy path's plan (mtr_dyn.dynamics.fast.numpy_plan): its masks, frames, stacked
Jacobians and scatters, against references that use no groups.

* the masks: ``lin_s + pri_s`` is a body's support among its group's columns, split by
  the column's kind (revolute or prismatic, base columns included);
* ``frame``: the world column axes and origins of forward kinematics, ``𝓘 = R I Rᵀ``;
* ``jacobians``: a group's stacked U holds each body's com Jacobian columns of
  mtr_dyn.dynamics.christoffel_tensor.body_columns, zero outside its support;
* the scatters put a block at exactly the (cols × cols) entries, by every branch (full,
  flat index, (row, column) indexing);
* D from the plan equals the literal D: the numpy per-body sum and, with numba, the
  compiled literal kernel.
"""

from __future__ import annotations

import numpy as np
import pytest
from helpers.kernel_cases import CASES, case, inertia_scale, numpy_D, random_tree, states
from helpers.tolerances import EPS, rel_err, sum_rtol

from mtr_dyn.dynamics.christoffel_tensor import body_columns
from mtr_dyn.dynamics.fast import dispatch, numpy_groups, numpy_plan
from mtr_dyn.kinematics.forward import forward_kinematics_batch

#: Stacked Jacobian columns: one cross product per entry, the same operands as the
#: reference's: a few eps of the lever arm (≤ a few m); 16 eps relative to 1 m + |U|.
COLUMN_RTOL = 16 * EPS

ROBOTS = [*CASES, "binary"]


def _robot(name: str):  # noqa: ANN202
    if name == "binary":
        return random_tree(3, parents=tuple((c - 1) // 2 for c in range(1, 24)))
    return case(name)


@pytest.mark.parametrize("name", ROBOTS)
def test_masks_split_each_support_by_kind(name: str) -> None:
    robot = _robot(name)
    pl = numpy_plan.plan(robot)
    off = robot.base_nv
    revolute = [False] * 3 + [True] * 3 if robot.floating_base else []
    revolute += [j.is_revolute for j in robot.joints]
    seen = []
    for g in pl.groups:
        for gi, b in enumerate(g.bodies):
            support = set(range(off)) | set(robot.support_dofs(int(b)))
            lin, pri = g.lin_s[gi, 0], g.pri_s[gi, 0]
            for i, c in enumerate(g.cols):
                inside = int(c) in support
                assert lin[i] == (1.0 if inside and revolute[c] else 0.0)
                assert pri[i] == (1.0 if inside and not revolute[c] else 0.0)
            seen.append(int(b))
        assert g.full == (g.cols.size == robot.nv)
    assert sorted(seen) == [b for b in range(len(robot.bodies)) if b or robot.floating_base]
    assert pl.col_body.tolist() == [0] * off + [j.parent for j in robot.joints]


@pytest.mark.parametrize("name", CASES)
def test_frame_and_jacobians_are_the_body_columns(name: str) -> None:
    robot = _robot(name)
    pl = numpy_plan.plan(robot)
    q = states(robot, 2, 1)[0]
    fr = numpy_plan.frame(robot, pl, q)
    kin = forward_kinematics_batch(robot, q)
    off = robot.base_nv
    assert np.array_equal(fr.zT[:, :, off:], np.swapaxes(kin.z, 1, 2))
    assert np.array_equal(fr.oT[:, :, off:], np.swapaxes(kin.o, 1, 2))
    cols = body_columns(robot, kin)
    for g in pl.groups:
        U, _, _ = numpy_plan.jacobians(fr, g)
        for gi, b in enumerate(g.bodies):
            bc = cols[int(b)]
            where = np.searchsorted(g.cols, bc.cols)
            ref = np.zeros((2, 6, g.cols.size))
            ref[:, 0:3, where] = np.swapaxes(bc.Jv, 1, 2)
            ref[:, 3:6, where] = np.swapaxes(bc.Jw, 1, 2)
            assert rel_err(U[:, gi], ref, 1.0 + np.abs(ref).max()) <= COLUMN_RTOL
            Iw = kin.R[:, b] @ robot.bodies[b].inertia @ np.swapaxes(kin.R[:, b], 1, 2)
            assert rel_err(fr.Iw[:, b], Iw) <= COLUMN_RTOL


def test_scatter_reaches_exactly_the_group_entries() -> None:
    robot = _robot("binary")
    pl = numpy_plan.plan(robot)
    n = robot.nv
    partial = [g for g in pl.groups if not g.full]
    assert partial
    for g in partial:
        expected = np.zeros((n, n))
        expected[np.ix_(g.cols, g.cols)] = 1.0
        block = np.ones((1, g.cols.size, g.cols.size))
        for variant in (g, numpy_plan._Group(g.bodies, g.cols, False, None, g.lin_s, g.pri_s)):
            out = np.zeros((1, n, n))
            numpy_plan.scatter(out, variant, block)
            assert np.array_equal(out[0], expected)
        vec = np.zeros((1, n))
        numpy_plan.scatter_vec(vec, g, np.ones((1, g.cols.size)))
        assert np.flatnonzero(vec[0]).tolist() == g.cols.tolist()
    full = numpy_plan._Group(pl.groups[0].bodies, np.arange(n), True, None, None, None)
    out = np.zeros((1, n, n))
    numpy_plan.scatter(out, full, np.ones((1, n, n)))
    assert np.all(out == 1.0)


@pytest.mark.parametrize("name", ROBOTS)
def test_D_from_the_plan_equals_the_literal_D(name: str) -> None:
    """Groups summed by BLAS against the per-body sum: sum_rtol(nb) of M L² + Σ tr I."""
    robot = _robot(name)
    pl = numpy_plan.plan(robot)
    q = states(robot, 3, 2)[0]
    D = numpy_groups.numpy_mass_matrix_of(pl, numpy_plan.frame(robot, pl, q))
    tol, floor = sum_rtol(len(robot.bodies)), inertia_scale(robot, q)
    refs = [numpy_D(robot, q)]
    if dispatch.numba_available():
        refs.append(dispatch.mass_matrix_chunk(robot, q, numba=True, literal=True))
    for ref in refs:
        for s in range(3):
            assert rel_err(D[s], ref[s], floor) <= tol


def test_work_budget_sets_the_states_per_pass(monkeypatch: pytest.MonkeyPatch) -> None:
    robot = random_tree(5)  # a fresh robot: its plan is built under the patched budget
    monkeypatch.setattr(numpy_plan, "WORK_BYTES_MAX", 1)
    pl = numpy_plan.build_plan(robot)
    assert pl.max_states == 1
    q = np.zeros((5, robot.nq))
    assert numpy_plan.passes(pl, q) == [slice(i, i + 1) for i in range(5)]
    monkeypatch.setattr(numpy_plan, "_FLAT_MAX", 0)
    assert all(g.flat is None for g in numpy_plan.build_plan(robot).groups)
