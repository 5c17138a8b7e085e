"""The compiled ∂τ/∂q, ∂τ/∂q̇ (mtr_dyn.compiled.kernels.rnea_derivatives), called as
``rnea_derivatives._compiled`` calls it, against central differences of the numpy
Newton-Euler recursion (newton_euler_numpy): along q by
mtr_dyn.model.configuration.integrate (the tangent direction v measures, for the base),
along q̇ by ``v ± h e_l``.

Tolerance: :data:`helpers.tolerances.FD_RTOL` relative to the force scale (the
difference quotient's truncation and cancellation errors; its comment has the sizes).
"""

from __future__ import annotations

import numpy as np
import pytest
from helpers.kernel_cases import CASES, case, force_scale, numpy_tau, states
from helpers.tolerances import FD_RTOL, FD_STEP, rel_err

pytest.importorskip("numba")

from mtr_dyn.compiled.kernels import rnea_derivatives as kernels  # noqa: E402
from mtr_dyn.compiled.packing import packed  # noqa: E402
from mtr_dyn.model.configuration import integrate  # noqa: E402


def _derivatives(robot, q, v, a, gravity=True):  # noqa: ANN001, ANN202
    pk = packed(robot)
    B, n = q.shape[0], robot.nv
    dq, dv = np.empty((B, n, n)), np.empty((B, n, n))
    Ag = np.zeros(6)
    if gravity:
        Ag[3:] = -robot.gravity
    kernels.rnea_derivatives_batch(
        q, v, a, Ag, pk.floating, pk.jpar, pk.jrev, pk.jC, pk.jp, pk.jPa, pk.jaxis, pk.mass,
        pk.com, pk.inertia, pk.parent, pk.carrier, pk.before, pk.sup, pk.nsup, pk.col_rev,
        dq, dv,
    )  # fmt: skip
    return dq, dv


def _central(robot, q, v, a, gravity):  # noqa: ANN001, ANN202
    """Central differences of numpy Newton-Euler along every tangent direction of q and v."""
    n, h = robot.nv, FD_STEP
    dq, dv = np.empty((n, n)), np.empty((n, n))
    for l in range(n):
        e = np.zeros(n)
        e[l] = h
        qp, qm = integrate(robot, q, e), integrate(robot, q, -e)
        tau = [numpy_tau(robot, x[None], v[None], a[None], gravity)[0] for x in (qp, qm)]
        dq[:, l] = (tau[0] - tau[1]) / (2 * h)
        tau = [numpy_tau(robot, q[None], x[None], a[None], gravity)[0] for x in (v + e, v - e)]
        dv[:, l] = (tau[0] - tau[1]) / (2 * h)
    return dq, dv


@pytest.mark.parametrize("gravity", [True, False], ids=["gravity", "no-gravity"])
@pytest.mark.parametrize("name", CASES)
def test_derivatives_equal_central_differences(name: str, gravity: bool) -> None:
    robot = case(name)
    q, v, a = states(robot, 2, 1)
    dq, dv = _derivatives(robot, q, v, a, gravity)
    floor = force_scale(robot, q, v, a)
    for s in range(2):
        ref_q, ref_v = _central(robot, q[s], v[s], a[s], gravity)
        assert rel_err(dq[s], ref_q, floor) <= FD_RTOL
        assert rel_err(dv[s], ref_v, floor) <= FD_RTOL


def test_at_rest_without_acceleration_only_gravity_is_left() -> None:
    """v = a = 0: ∂τ/∂q̇ is zero (τ is quadratic in q̇) and without gravity so is ∂τ/∂q."""
    robot = case("tree_floating")
    q = states(robot, 2, 2)[0]
    zero = np.zeros((2, robot.nv))
    dq, dv = _derivatives(robot, q, zero, zero, gravity=False)
    assert np.all(dq == 0.0) and np.all(dv == 0.0)
    dq, dv = _derivatives(robot, q, zero, zero, gravity=True)
    assert np.all(dv == 0.0) and np.abs(dq).max() > 0.0
