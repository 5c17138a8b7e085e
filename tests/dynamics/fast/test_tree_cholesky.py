"""Featherstone's tree Cholesky ``D = Lᵀ L`` (``_numba_rnea.tree_ltl``) against numpy.

``D = Lᵀ L`` with L lower triangular is the ordinary Cholesky factor of D with its
rows and columns reversed: with P the reversal, ``P D P = (P Lᵀ P)(P Lᵀ P)ᵀ`` and
``P Lᵀ P`` is lower triangular with a positive diagonal, so it is
``np.linalg.cholesky(P D P)``. The matrices are drawn with the sparsity of a random
tree (``D_ij ≠ 0`` only when i and j lie on one root path), as a joint-space inertia
has.
"""

from __future__ import annotations

import numpy as np
import pytest
from helpers.tolerances import EPS, rel_err
from hypothesis import given
from hypothesis import strategies as st

from mtr_dyn.dynamics.fast import dispatch as fastpath

pytestmark = pytest.mark.skipif(not fastpath.numba_available(), reason="numba is not installed")

# The Cholesky factor's forward error is ≤ c n eps cond(D) relative (Higham, Accuracy
# and Stability, Thm 10.8 with the perturbation bound of the factor), for both
# factorisations: 8 eps per dof and unit of condition number leaves a wide margin for c.
FACTOR_RTOL_PER_DOF_COND = 8 * EPS


def _tree(rng: np.random.Generator, n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A random tree on columns 0..n−1 (parent < child, −1 for a root) as ``(parent,
    ncs, colsup)``: column k's ancestors, increasing, ending with k."""
    parent = np.array([-1] + [int(rng.integers(-1, k)) for k in range(1, n)])
    chains = []
    for k in range(n):
        c, i = [], k
        while i >= 0:
            c.append(i)
            i = parent[i]
        chains.append(c[::-1])
    smax = max(len(c) for c in chains)
    colsup = np.zeros((n, smax), dtype=np.int64)
    for k, c in enumerate(chains):
        colsup[k, : len(c)] = c
    return parent, np.array([len(c) for c in chains], dtype=np.int64), colsup


def _tree_spd(rng: np.random.Generator, ncs: np.ndarray, colsup: np.ndarray) -> np.ndarray:
    """``Lᵀ L`` for a random L of the tree's pattern (``L_kj ≠ 0`` for j an ancestor of
    k): D then has the tree's sparsity and eigenvalues away from 0."""
    n = ncs.shape[0]
    L = np.zeros((n, n))
    for k in range(n):
        L[k, colsup[k, : ncs[k] - 1]] = rng.uniform(-1.0, 1.0, ncs[k] - 1)
        L[k, k] = rng.uniform(0.5, 3.0)
    return L.T @ L


@given(st.integers(0, 2**32 - 1), st.integers(1, 40))
def test_tree_factor_equals_numpy_cholesky(seed: int, n: int) -> None:
    from mtr_dyn.compiled.kernels.rnea import tree_ltl

    rng = np.random.default_rng(seed)
    _, ncs, colsup = _tree(rng, n)
    D = _tree_spd(rng, ncs, colsup)
    F = D.copy()
    assert tree_ltl(F, ncs, colsup)
    L = np.tril(F)
    ref = np.linalg.cholesky(D[::-1, ::-1])[::-1, ::-1].T  # P chol(P D P)ᵀ P
    tol = FACTOR_RTOL_PER_DOF_COND * n * float(np.linalg.cond(D))
    assert rel_err(L, ref) <= tol
    assert rel_err(L.T @ L, D) <= tol
    outside = np.tril(np.ones((n, n), dtype=bool))  # entries off the tree pattern stay 0
    for k in range(n):
        outside[k, colsup[k, : ncs[k]]] = False
    assert not np.any(L[outside])


@given(st.integers(0, 2**32 - 1), st.integers(1, 40), st.integers(1, 4))
def test_tree_solve_equals_numpy_solve(seed: int, n: int, B: int) -> None:
    from mtr_dyn.compiled.kernels.rnea import tree_cholesky_solve_batch

    rng = np.random.default_rng(seed)
    _, ncs, colsup = _tree(rng, n)
    D = np.stack([_tree_spd(rng, ncs, colsup) for _ in range(B)])
    r = rng.normal(size=(B, n))
    x, ok = r.copy(), np.empty(B, dtype=np.int64)
    tree_cholesky_solve_batch(D.copy(), x, ncs, colsup, ok)
    assert ok.all()
    for i in range(B):
        tol = FACTOR_RTOL_PER_DOF_COND * n * float(np.linalg.cond(D[i]))
        assert rel_err(x[i], np.linalg.solve(D[i], r[i])) <= tol


def test_not_positive_definite_is_reported() -> None:
    from mtr_dyn.compiled.kernels.rnea import tree_cholesky_solve_batch

    rng = np.random.default_rng(1)
    _, ncs, colsup = _tree(rng, 5)
    good = _tree_spd(rng, ncs, colsup)
    bad = good.copy()
    bad[2, 2] = -1.0
    nan = good.copy()
    nan[4, 4] = np.nan
    D = np.stack([good, bad, nan])
    ok = np.empty(3, dtype=np.int64)
    tree_cholesky_solve_batch(D, np.ones((3, 5)), ncs, colsup, ok)
    assert ok.tolist() == [1, 0, 0]


@pytest.mark.engines
@pytest.mark.parametrize("name", ["panda", "talos"])
def test_robot_mass_matrices(name: str) -> None:
    """``rnea_path.tree_cholesky_solve`` on D of a real tree (talos: a floating base, two
    legs, two arms, a head) equals ``np.linalg.solve``."""
    import mtr_dyn
    from mtr_dyn.dynamics import euler_lagrange as dyn
    from mtr_dyn.dynamics.fast import rnea_path
    from mtr_dyn.io.registry import robot_record

    rec = robot_record(name)
    robot = mtr_dyn.load_urdf(rec.urdf_path, rec.free_flyer)
    rng = np.random.default_rng(4)
    q = np.zeros((5, robot.nq))
    q[:, robot.base_nq :] = rng.uniform(-np.pi, np.pi, (5, robot.n_joints))
    if robot.floating_base:
        q[:, 6] = 1.0
    D = dyn.mass_matrix(robot, q)
    X = rng.normal(size=(5, robot.nv))
    x, ok = rnea_path.tree_cholesky_solve(robot, D, X)
    assert ok
    for i in range(5):
        tol = FACTOR_RTOL_PER_DOF_COND * robot.nv * float(np.linalg.cond(D[i]))
        assert rel_err(x[i], np.linalg.solve(D[i], X[i])) <= tol
