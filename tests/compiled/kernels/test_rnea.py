"""The compiled Newton-Euler recursion and tree Cholesky (mtr_dyn.compiled.kernels.rnea),
called as mtr_dyn.dynamics.fast.rnea_path calls them (``(fb, ib)`` of ``packed(robot)``,
a shared (1, nv) zero row for a term switched off).

* ``τ = D q̈ + C q̇ + g`` equals the numpy recursion (newton_euler_numpy) and the
  Euler-Lagrange route: the numpy per-body D, the Christoffel-tensor C
  (coriolis_matrix_tensor) and g; the flags drop exactly their terms; the elbow's closed
  forms.
* ``tree_ltl``: ``D = Lᵀ L`` is np.linalg.cholesky of D with rows and columns reversed;
  ``tree_cholesky_solve_batch`` equals numpy.linalg.solve and flags a D that is not
  positive definite.
"""

from __future__ import annotations

import numpy as np
import pytest
from helpers.kernel_cases import (
    CASES,
    case,
    elbow,
    elbow_terms,
    force_scale,
    numpy_D,
    numpy_tau,
    states,
)
from helpers.tolerances import CLOSED_FORM_RTOL, EPS, algorithm_rtol, rel_err

pytest.importorskip("numba")

from mtr_dyn.compiled.kernels import rnea  # noqa: E402
from mtr_dyn.compiled.packing import packed  # noqa: E402
from mtr_dyn.dynamics.euler_lagrange import coriolis_matrix_tensor  # noqa: E402

B = 4

#: Cholesky factors and solves: forward error ≤ c n eps cond(D) relative (Higham, Thm
#: 10.4 / 10.8); 8 eps per dof and unit of condition number leaves a margin for c.
FACTOR_RTOL_PER_DOF_COND = 8 * EPS


def _tau(robot, q, v, a, gravity=True):  # noqa: ANN001, ANN202
    pk = packed(robot)
    zero = np.zeros((1, robot.nv))
    out = np.empty((q.shape[0], robot.nv))
    g = pk.gravity if gravity else np.zeros(3)
    rnea.rnea_batch(q, zero if v is None else v, zero if a is None else a, v is not None,
                    a is not None, g, pk.fb, pk.ib, out)  # fmt: skip
    return out


@pytest.mark.parametrize("name", CASES)
def test_tau_equals_numpy_newton_euler_and_euler_lagrange(name: str) -> None:
    """Other algorithms: algorithm_rtol(nb) of the force scale M (L|g| + L²(|q̈| + |q̇|²))."""
    robot = case(name)
    q, v, a = states(robot, B, 1)
    tol, floor = algorithm_rtol(len(robot.bodies)), force_scale(robot, q, v, a)
    tau = _tau(robot, q, v, a)
    g = _tau(robot, q, None, None)
    D = numpy_D(robot, q)
    C = coriolis_matrix_tensor(robot, q, v)
    for s in range(B):
        assert rel_err(tau[s], numpy_tau(robot, q, v, a)[s], floor) <= tol
        lagrange = D[s] @ a[s] + C[s] @ v[s] + g[s]
        assert rel_err(tau[s], lagrange, floor) <= tol
    for args, gravity in [((v, None), True), ((None, a), True), ((None, None), True),
                          ((v, None), False), ((v, a), False)]:  # fmt: skip
        got, ref = _tau(robot, q, *args, gravity), numpy_tau(robot, q, *args, gravity)
        assert max(rel_err(got[s], ref[s], floor) for s in range(B)) <= tol


def test_flags_drop_their_terms() -> None:
    """τ(v, a) − τ(v, ·) is D a; τ(v, ·) − τ(·, ·) is C q̇ (the numpy D and tensor C)."""
    robot = case("tree_floating")
    q, v, a = states(robot, B, 2)
    floor = force_scale(robot, q, v, a)
    tol = algorithm_rtol(len(robot.bodies))
    Da = _tau(robot, q, v, a) - _tau(robot, q, v, None)
    Cv = _tau(robot, q, v, None) - _tau(robot, q, None, None)
    D, C = numpy_D(robot, q), coriolis_matrix_tensor(robot, q, v)
    for s in range(B):
        assert rel_err(Da[s], D[s] @ a[s], floor) <= tol
        assert rel_err(Cv[s], C[s] @ v[s], floor) <= tol


def test_elbow_closed_forms() -> None:
    robot = elbow()
    q, v, a = states(robot, 3, 3)
    tau = _tau(robot, q, v, a)
    for s in range(3):
        D, cq, g = elbow_terms(q[s], v[s])
        floor = 10.0 * (1.0 + v[s] @ v[s] + np.abs(a[s]).sum())
        assert rel_err(tau[s], D @ a[s] + cq + g, floor) <= CLOSED_FORM_RTOL


@pytest.mark.parametrize("name", ["panda", "tree", "tree_floating"])
def test_tree_ltl_is_the_reversed_cholesky_factor(name: str) -> None:
    robot = case(name)
    pk = packed(robot)
    q = states(robot, 1, 4)[0]
    D = numpy_D(robot, q)[0]
    work = D.copy()
    assert rnea.tree_ltl(work, pk.ncs, pk.colsup)
    L = np.tril(work)
    P = np.eye(robot.nv)[::-1]
    # D = Lᵀ L gives P D P = (P Lᵀ P)(P Lᵀ P)ᵀ, P Lᵀ P lower: numpy's factor of P D P.
    ref = (P @ np.linalg.cholesky(P @ D @ P) @ P).T
    tol = FACTOR_RTOL_PER_DOF_COND * robot.nv * np.linalg.cond(D)
    assert rel_err(L, ref) <= tol
    assert rel_err(L.T @ L, D) <= tol


@pytest.mark.parametrize("name", ["panda", "tree_floating"])
def test_tree_cholesky_solve_equals_numpy_solve(name: str) -> None:
    robot = case(name)
    pk = packed(robot)
    q, _, a = states(robot, 3, 5)
    D = numpy_D(robot, q)
    D[2] = -D[2]  # not positive definite: flagged, X[2] left as it was
    X = a.copy()
    ok = np.empty(3, dtype=np.int64)
    rnea.tree_cholesky_solve_batch(D, X, pk.ncs, pk.colsup, ok)
    assert ok.tolist() == [1, 1, 0]
    for s in range(2):
        tol = FACTOR_RTOL_PER_DOF_COND * robot.nv * np.linalg.cond(D[s])
        assert rel_err(X[s], np.linalg.solve(D[s], a[s])) <= tol
