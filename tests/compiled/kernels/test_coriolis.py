"""The compiled C(q, q̇) (mtr_dyn.compiled.kernels.coriolis), called as
mtr_dyn.compiled.single_state calls it, against the lecture's route: the Christoffel
symbols of the exact ∂D/∂q contracted with q̇, minus the Boltzmann-Hamel term
(mtr_dyn.dynamics.euler_lagrange.coriolis_matrix_tensor, numpy).

Also the laws: ``C q̇`` is the bias of the numpy Newton-Euler recursion without gravity,
``C`` is linear in q̇ (``C(q, 2q̇) = 2 C(q, q̇)``), and the batch entry stops at the
first state it refuses.
"""

from __future__ import annotations

import numpy as np
import pytest
from helpers.kernel_cases import CASES, case, elbow, elbow_terms, inertia_scale, numpy_tau, states
from helpers.tolerances import CLOSED_FORM_RTOL, algorithm_rtol, rel_err, sum_rtol

pytest.importorskip("numba")

from mtr_dyn.compiled.kernels import coriolis, single  # noqa: E402
from mtr_dyn.compiled.packing import packed  # noqa: E402
from mtr_dyn.dynamics.euler_lagrange import coriolis_matrix_tensor  # noqa: E402


def _C(robot, q, v):  # noqa: ANN001, ANN202
    pk = packed(robot)
    out = np.empty((robot.nv, robot.nv))
    return coriolis.coriolis_one(q, v, pk.fb, pk.ib, out), out


@pytest.mark.parametrize("name", CASES)
def test_C_equals_the_christoffel_tensor_route(name: str) -> None:
    """Same per-body terms, contracted in another order: sum_rtol(nb) of the scale
    (M L² + Σ tr I)(1 + |q̇|²)."""
    robot = case(name)
    q, v, _ = states(robot, 3, 1)
    ref = coriolis_matrix_tensor(robot, q, v)
    floor = inertia_scale(robot, q) * (1.0 + float(np.max(np.sum(v**2, axis=1))))
    bias = numpy_tau(robot, q, v, None, gravity=False)
    for s in range(3):
        status, C = _C(robot, q[s].copy(), v[s].copy())
        assert status == single.ST_OK
        assert rel_err(C, ref[s], floor) <= sum_rtol(len(robot.bodies))
        assert rel_err(C @ v[s], bias[s], floor) <= algorithm_rtol(len(robot.bodies))
        status, C2 = _C(robot, q[s].copy(), 2.0 * v[s])
        assert rel_err(C2, 2.0 * C, 2.0 * floor) <= sum_rtol(len(robot.bodies))


def test_elbow_closed_form() -> None:
    robot = elbow()
    q, v, _ = states(robot, 3, 2)
    for s in range(3):
        status, C = _C(robot, q[s].copy(), v[s].copy())
        assert status == single.ST_OK
        assert rel_err(C @ v[s], elbow_terms(q[s], v[s])[1], 1.0 + v[s] @ v[s]) <= (
            CLOSED_FORM_RTOL
        )


def test_batch_and_refusals() -> None:
    robot = case("tree_floating")
    pk = packed(robot)
    q, v, _ = states(robot, 3, 3)
    out = np.empty((3, robot.nv, robot.nv))
    assert coriolis.coriolis_batch(q, v, pk.fb, pk.ib, out) == single.ST_OK
    for s in range(3):
        assert np.array_equal(out[s], _C(robot, q[s].copy(), v[s].copy())[1])
    bad_v = v.copy()
    bad_v[1, 0] = np.inf
    assert coriolis.coriolis_batch(q, bad_v, pk.fb, pk.ib, out) == single.ST_BAD_INPUT
    bad_q = q.copy()
    bad_q[2, 3:7] *= 1.5  # a quaternion far from unit norm
    assert coriolis.coriolis_batch(bad_q, v, pk.fb, pk.ib, out) == single.ST_BAD_INPUT
