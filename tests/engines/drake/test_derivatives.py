"""engines/drake/derivatives.py: Drake's AutoDiff derivatives of the dynamics, in our
layout and tangent space, against central differences of the adapter's own quantities
along our integrate, on the two-link arm of tests/helpers/two_link.py with a fixed and a
floating base (the floating one exercises the quaternion and velocity-map tangents)."""

from __future__ import annotations

import numpy as np
import pytest
from helpers import two_link as arm

pytestmark = pytest.mark.engines

#: AutoDiff is exact to rounding; the central difference (h = 1e-6) of the adapter's
#: values is good to ~1e-7 relative here (measured 1.2e-7 on ∂q̈/∂q, floating, where the
#: forward dynamics solves with M); a missing chain-rule term is O(1).
RTOL = 1e-6

@pytest.fixture(scope="module", params=[False, True], ids=["fixed", "floating"])
def case(request, tmp_path_factory):
    from mtr_dyn.engines.drake.adapter import load_drake

    return arm.floating_case(load_drake, tmp_path_factory.mktemp("arm"), request.param)


def _steps(ours):
    from mtr_dyn.model.configuration import integrate

    return (lambda q0, d: integrate(ours, q0, d)), (lambda x0, d: x0 + d)


def test_gravity_and_inverse_dynamics_derivatives(case) -> None:
    from mtr_dyn.engines.drake import derivatives as d

    ours, e, q, v, a, _ = case
    along_q, along_x = _steps(ours)
    assert arm.rel(d.gravity_derivatives(e, q), arm.central(e.gravity, q, along_q, e.nv)) < RTOL
    dq, dv = d.inverse_dynamics_derivatives(e, q, v, a)
    fd_q = arm.central(lambda qq: e.inverse_dynamics(qq, v, a), q, along_q, e.nv)
    fd_v = arm.central(lambda vv: e.inverse_dynamics(q, vv, a), v, along_x, e.nv)
    assert arm.rel(dq, fd_q) < RTOL
    assert arm.rel(dv, fd_v) < RTOL


def test_forward_dynamics_derivatives(case) -> None:
    from mtr_dyn.engines.drake import derivatives as d

    ours, e, q, v, _, tau = case
    along_q, along_x = _steps(ours)
    out = d.forward_dynamics_derivatives(e, q, v, tau)
    fd_q = arm.central(lambda qq: e.forward_dynamics(qq, v, tau), q, along_q, e.nv)
    fd_v = arm.central(lambda vv: e.forward_dynamics(q, vv, tau), v, along_x, e.nv)
    assert arm.rel(out[0], fd_q) < RTOL
    assert arm.rel(out[1], fd_v) < RTOL
    # ∂q̈/∂τ = M⁻¹ (q̈ = M⁻¹ (τ − b)).
    np.testing.assert_allclose(out[2], np.linalg.inv(e.mass_matrix(q)), rtol=1e-6, atol=1e-9)
