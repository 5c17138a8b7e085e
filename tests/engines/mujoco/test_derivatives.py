"""engines/mujoco/derivatives.py: MuJoCo's finite-difference derivatives of the dynamics,
brought into our layout and tangent space, against central differences of the adapter's
own quantities along our integrate, on the two-link arm of tests/helpers/two_link.py
with a fixed and a floating base (the floating one exercises the velocity-map tangents)."""

from __future__ import annotations

import pytest
from helpers import two_link as arm

pytestmark = pytest.mark.engines

#: MuJoCo differentiates by finite differences itself (mjd_*FD): two FD schemes agree to
#: ~1e-7 relative here; 1e-5 leaves room, while a missing chain-rule term is O(1).
RTOL = 1e-5

@pytest.fixture(scope="module", params=[False, True], ids=["fixed", "floating"])
def case(request, tmp_path_factory):
    from mtr_dyn.engines.mujoco.adapter import load_mujoco

    return arm.floating_case(load_mujoco, tmp_path_factory.mktemp("arm"), request.param)


def test_derivatives_match_central_differences(case) -> None:
    from mtr_dyn.engines.mujoco import derivatives

    errors = arm.derivative_errors(derivatives, case)
    assert {name: err for name, err in errors.items() if not err < RTOL} == {}
