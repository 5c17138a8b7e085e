"""engines/drake/derivatives.py: Drake's AutoDiff derivatives of the dynamics, in our
layout and tangent space, against central differences of the adapter's own quantities
along our integrate, on the two-link arm of tests/helpers/two_link.py with a fixed and a
floating base (the floating one exercises the quaternion and velocity-map tangents)."""

from __future__ import annotations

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


def test_derivatives_match_central_differences(case) -> None:
    from mtr_dyn.engines.drake import derivatives

    errors = arm.derivative_errors(derivatives, case)
    assert {name: err for name, err in errors.items() if not err < RTOL} == {}
