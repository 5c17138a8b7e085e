"""D by composite inertias equals the lecture's literal sum over bodies (issue 15).

``mass_matrix_composite`` (``D_ij = S_iᵀ I^c_βj S_j``, the sum exchanged over subtrees)
on random trees against the numpy path of ``mass_matrix`` (the literal
``Σ_b m J_vᵀ J_v + J_ωᵀ R I Rᵀ J_ω`` by stacked link Jacobians), both of its own
paths (numpy and compiled).

Not the default of ``mass_matrix``: its inertias are taken about the world origin,
so an entry that is small next to ``m |c|²`` (|c| the com's distance from the
origin) loses digits to cancellation. Measured: the PUMA 560's d66 = I6_zz = 4e-5
kg m² comes out 4e-14 relative off (the literal sum: within 16 eps), though
norm-wise the two agree to 1e-16.
"""

from __future__ import annotations

import numpy as np
import pytest
from _ball_robots import ball_tree
from _record import record
from _tolerances import SUM_RTOL_PER_BODY, rel_err
from hypothesis import given
from strategies import ball_robots, configurations, robots

import mtr_dyn
from mtr_dyn import fastpath
from mtr_dyn.composite_inertia import mass_matrix_composite

MIN_MASS, MAX_MASS = 1e-3, 1e3


def _literal(robot, q) -> np.ndarray:
    return fastpath.mass_matrix_chunk(robot, q[None], numba=False)[0]


@given(
    robots(8, None, MIN_MASS, MAX_MASS).flatmap(
        lambda rs: configurations(rs[0]).map(lambda q: (rs[0], q))
    )
)
def test_composite_equals_the_literal_sum(case: tuple) -> None:
    robot, q = case
    ref = _literal(robot, q)
    tol = SUM_RTOL_PER_BODY * len(robot.bodies)
    paths = [False, True] if fastpath.numba_available() else [False]
    err = max(rel_err(mass_matrix_composite(robot, q, numba=p), ref) for p in paths)
    record("D composite inertias vs literal sum", err, tol)
    assert err <= tol


@given(
    ball_robots(8, None, MIN_MASS, MAX_MASS).flatmap(
        lambda r: configurations(r).map(lambda q: (r, q))
    )
)
def test_composite_equals_the_literal_sum_with_ball_joints(case: tuple) -> None:
    robot, q = case
    ref = _literal(robot, q)
    tol = SUM_RTOL_PER_BODY * len(robot.bodies)
    err = rel_err(mass_matrix_composite(robot, q), ref)
    record("D composite inertias vs literal sum (ball joints)", err, tol)
    assert err <= tol


def test_a_batch_and_bad_input() -> None:
    robot = ball_tree(0, kinds=("revolute", "prismatic", "revolute"), floating_base=True)
    qb = mtr_dyn.random_configuration(robot, np.random.default_rng(0), size=3)
    batch = mass_matrix_composite(robot, qb)
    np.testing.assert_array_equal(batch, np.stack([mass_matrix_composite(robot, q) for q in qb]))
    with pytest.raises(mtr_dyn.StateError):
        mass_matrix_composite(robot, np.full(robot.nq + 1, 0.1))
