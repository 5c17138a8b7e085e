"""The literal per-body kernels (mtr_dyn.compiled.kernels.literal), called as
``dispatch._nb_mass_matrix(literal=True)`` calls them, against independent routes.

* D: the numpy per-body sum of mtr_dyn.dynamics.christoffel_tensor (the same sum in
  another order, another implementation), the planar elbow's closed form, symmetry and
  positive definiteness; the kernel adds into ``out``.
* The bias ``C q̇ + g (+ D q̈)``: the numpy Newton-Euler recursion (another algorithm),
  and the elbow's closed forms.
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
    inertia_scale,
    numpy_D,
    numpy_tau,
    states,
)
from helpers.tolerances import CLOSED_FORM_RTOL, algorithm_rtol, sum_rtol

pytest.importorskip("numba")

from helpers.tolerances import rel_err  # noqa: E402

from mtr_dyn.compiled.kernels import literal  # noqa: E402
from mtr_dyn.compiled.packing import packed  # noqa: E402

B = 4  # states per call: the kernel's per-state loop reuses its work arrays


def _D(robot, q, out=None):  # noqa: ANN001, ANN202
    pk = packed(robot)
    if out is None:
        out = np.zeros((q.shape[0], robot.nv, robot.nv))
    literal.mass_matrix_batch(np.ascontiguousarray(q), *pk.model_args, pk.armature, out)
    return out


def _bias(robot, q, v, a, use_v, use_a, gravity=True):  # noqa: ANN001, ANN202
    pk = packed(robot)
    out = np.empty((q.shape[0], robot.nv))
    g = pk.gravity if gravity else np.zeros(3)
    literal.bias_batch(q, v, a, use_v, use_a, g, *pk.model_args, pk.col_body, pk.armature, out)
    return out


@pytest.mark.parametrize("name", CASES)
def test_D_equals_the_numpy_per_body_sum(name: str) -> None:
    """Same per-body terms, other summation order: sum_rtol(nb) of ``M L² + Σ tr I``."""
    robot = case(name)
    q = states(robot, B, 1)[0]
    D, ref = _D(robot, q), numpy_D(robot, q)
    tol, floor = sum_rtol(len(robot.bodies)), inertia_scale(robot, q)
    for s in range(B):
        assert rel_err(D[s], ref[s], floor) <= tol
        assert np.array_equal(D[s], D[s].T)  # mirrored, not summed twice
        assert np.linalg.eigvalsh(D[s]).min() > 0.0


def test_D_adds_into_out() -> None:
    """``out[s] += D(q_s)``: a prefilled out comes back holding its values plus D (each
    body's term rounds against the prefilled value: sum_rtol(nb) of that value's size)."""
    robot = case("tree")
    q = states(robot, 2, 2)[0]
    base = np.full((2, robot.nv, robot.nv), 3.0)
    D = _D(robot, q)
    assert rel_err(_D(robot, q, base.copy()), base + D) <= sum_rtol(len(robot.bodies))


def test_elbow_closed_forms() -> None:
    """A handful of flops on O(1) numbers: CLOSED_FORM_RTOL of the terms' size."""
    robot = elbow()
    q, v, _ = states(robot, 3, 3)
    D = _D(robot, q)
    zero = np.zeros((1, robot.nv))
    g = _bias(robot, q, zero, zero, False, False)
    c = _bias(robot, q, v, zero, True, False, gravity=False)
    for s in range(3):
        D_ref, c_ref, g_ref = elbow_terms(q[s], v[s])
        assert rel_err(D[s], D_ref, 1.0) <= CLOSED_FORM_RTOL
        assert rel_err(g[s], g_ref, 10.0) <= CLOSED_FORM_RTOL
        assert rel_err(c[s], c_ref, 1.0 + v[s] @ v[s]) <= CLOSED_FORM_RTOL


@pytest.mark.parametrize("name", CASES)
def test_bias_equals_numpy_newton_euler(name: str) -> None:
    """Two algorithms (sum over bodies, recursion): algorithm_rtol(nb) of the force scale."""
    robot = case(name)
    q, v, a = states(robot, B, 4)
    tol, floor = algorithm_rtol(len(robot.bodies)), force_scale(robot, q, v, a)
    zero = np.zeros((1, robot.nv))
    cases = [
        (_bias(robot, q, v, a, True, True), numpy_tau(robot, q, v, a)),
        (_bias(robot, q, v, zero, True, False), numpy_tau(robot, q, v, None)),
        (_bias(robot, q, zero, a, False, True), numpy_tau(robot, q, None, a)),
        (_bias(robot, q, zero, zero, False, False), numpy_tau(robot, q, None, None)),
        (_bias(robot, q, v, zero, True, False, False), numpy_tau(robot, q, v, None, False)),
    ]
    for got, ref in cases:
        for s in range(B):
            assert rel_err(got[s], ref[s], floor) <= tol
