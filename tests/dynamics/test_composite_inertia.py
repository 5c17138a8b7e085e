"""D by composite bodies equals the lecture's literal sum over bodies (issue 15).

``mass_matrix_composite`` (``D_ij = M J_v,i(c)ᵀ J_v,j(c) + J_ω,iᵀ 𝓘^c J_ω,j`` for the
subtree beyond the deeper joint: the sum exchanged over subtrees, the default of
``mass_matrix``) on random trees against the literal ``Σ_b m J_vᵀ J_v + J_ωᵀ R I Rᵀ J_ω``
(``fastpath.mass_matrix_chunk(..., literal=True)``, numpy: stacked link Jacobians),
both of its own paths (numpy and compiled).

Entry-wise accuracy: the composites are combined about their own coms (parallel
axes), so no term of size ``m |c|²`` (|c| the distance from the world origin) enters;
the PUMA 560's d66 = I6_zz is held to 16 eps in tests/dynamics/test_euler_lagrange.py
(with inertias about the world origin it came out 4e-14 relative off).
"""

from __future__ import annotations

import numpy as np
import pytest
from helpers.ball_robots import ball_tree
from helpers.record import record
from helpers.strategies import ball_robots, configurations, robots
from helpers.tolerances import SUM_RTOL_PER_BODY, rel_err
from hypothesis import given

import mtr_dyn
from mtr_dyn.dynamics.composite_inertia import mass_matrix_composite
from mtr_dyn.dynamics.fast import dispatch as fastpath

MIN_MASS, MAX_MASS = 1e-3, 1e3


def _literal(robot, q) -> np.ndarray:
    return fastpath.mass_matrix_chunk(robot, q[None], numba=False, literal=True)[0]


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


def test_a_batch_across_block_boundaries_gives_the_bits_of_single_states() -> None:
    """The compiled loop works on blocks of states (SIMD lanes) and pads the last one:
    every state's bits are those of the one-state loop, whatever its lane or block."""
    if not fastpath.numba_available():
        pytest.skip("numba not installed")
    from mtr_dyn.compiled.kernels import composite as _numba_composite

    robot = ball_tree(1, kinds=("revolute", "prismatic", "revolute"), floating_base=True)
    B = 2 * _numba_composite.BLOCK + 3
    qb = mtr_dyn.random_configuration(robot, np.random.default_rng(1), size=B)
    batch = mass_matrix_composite(robot, qb, numba=True)
    singles = np.stack([mass_matrix_composite(robot, q, numba=True) for q in qb])
    np.testing.assert_array_equal(batch, singles)
    np.testing.assert_array_equal(batch[5:], mass_matrix_composite(robot, qb[5:], numba=True))


def test_a_batch_and_bad_input() -> None:
    robot = ball_tree(0, kinds=("revolute", "prismatic", "revolute"), floating_base=True)
    qb = mtr_dyn.random_configuration(robot, np.random.default_rng(0), size=3)
    batch = mass_matrix_composite(robot, qb)
    np.testing.assert_array_equal(batch, np.stack([mass_matrix_composite(robot, q) for q in qb]))
    with pytest.raises(mtr_dyn.StateError):
        mass_matrix_composite(robot, np.full(robot.nq + 1, 0.1))
