"""engines/conventions/armature.py: reflected rotor inertia ``I n²`` and the SRDF's
``<rotor_params>`` as an array in the order asked."""

from __future__ import annotations

import numpy as np
import pytest

from mtr_dyn.engines.conventions.armature import armature_from_rotor, armature_from_srdf


def test_reflected_inertia_is_rotor_times_gear_squared() -> None:
    # A rotor of 2e-5 kg m² behind a 100:1 gear: ½ I (n q̇)² = ½ (0.2) q̇².
    assert armature_from_rotor(2e-5, 100) == pytest.approx(0.2)
    assert armature_from_rotor(1.5, -3) == pytest.approx(13.5)  # a reversed gear: same
    assert armature_from_rotor(0.0, 50) == 0.0


def test_srdf_rotor_params_in_the_order_asked(tmp_path) -> None:
    srdf = tmp_path / "arm.srdf"
    srdf.write_text(
        '<?xml version="1.0"?>\n<robot name="arm">\n  <rotor_params>\n'
        '    <joint name="j1" mass="1e-4" gear_ratio="50"/>\n'
        '    <joint name="j3" mass="2e-4" gear_ratio="10"/>\n'
        '    <joint name="other_robot_joint" mass="1" gear_ratio="1"/>\n'
        "  </rotor_params>\n</robot>\n"
    )
    arm = armature_from_srdf(srdf, ["j3", "j2", "j1"])
    assert isinstance(arm, np.ndarray) and arm.dtype == float
    np.testing.assert_allclose(arm, [2e-4 * 100, 0.0, 1e-4 * 2500])


def test_srdf_without_rotor_params_is_all_zero(tmp_path) -> None:
    srdf = tmp_path / "none.srdf"
    srdf.write_text('<?xml version="1.0"?>\n<robot name="arm"/>\n')
    assert armature_from_srdf(srdf, ("a", "b")).tolist() == [0.0, 0.0]
