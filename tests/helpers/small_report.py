"""A cross-check document from a real run of a few robots, for the report tests: one
that agrees (panda), one that disagrees by construction (MuJoCo's copy of one body gets
a heavier mass), one MuJoCo refuses (an inertia that violates the triangle inequality);
the last two carry hostile names (``<script>``, quotes, ``javascript:``) in robot, link
and joint names, which must reach the page as text."""

from __future__ import annotations

from pathlib import Path
from xml.sax.saxutils import quoteattr

import pytest

ROBOT_NAME = "<script>document.title='PWNED'</script>"
LINK_NAME = 'arm"<script>alert(1)</script>'
JOINT_NAME = "javascript:alert('j')<b>"
#: Factor applied to one body's mass in MuJoCo only: a disagreement by construction.
MASS_FACTOR = 1.5
SAMPLES = 4


def _urdf(link_name: str, joint_name: str, bad_inertia: bool = False) -> str:
    """A two-link arm; ``bad_inertia`` makes link 2's tensor violate Ixx + Iyy >= Izz."""
    izz = "0.05" if bad_inertia else "0.002"
    return f"""<?xml version="1.0"?>
<robot name="hostile">
  <link name="base"/>
  <link name={quoteattr(link_name)}>
    <inertial><origin xyz="0.1 0 0" rpy="0 0 0"/><mass value="1.2"/>
      <inertia ixx="0.002" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.011"/></inertial>
  </link>
  <link name="tip">
    <inertial><origin xyz="0.05 0.01 0" rpy="0 0 0"/><mass value="0.7"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.003" iyz="0" izz="{izz}"/></inertial>
  </link>
  <joint name={quoteattr(joint_name)} type="revolute">
    <parent link="base"/><child link={quoteattr(link_name)}/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="10" velocity="3"/>
  </joint>
  <joint name="elbow&quot;'" type="revolute">
    <parent link={quoteattr(link_name)}/><child link="tip"/>
    <origin xyz="0.2 0 0" rpy="0.3 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2" upper="2" effort="10" velocity="3"/>
  </joint>
</robot>
"""


def small_report_doc(tmp: Path, monkeypatch: pytest.MonkeyPatch) -> dict:
    """A cross-check document of three robots (see the module docstring)."""
    import mtr_dyn.engines as engines
    from mtr_dyn.validation import RobotSource, check_robot, results_document, standard_sources

    good = tmp / "hostile.urdf"
    good.write_text(_urdf(LINK_NAME, JOINT_NAME))
    bad = tmp / "refused.urdf"
    bad.write_text(_urdf(LINK_NAME, JOINT_NAME, bad_inertia=True))
    real_load = engines.load_mujoco

    def heavier_link(*args, **kwargs):
        robot = real_load(*args, **kwargs)
        body = robot.model.body(LINK_NAME).id
        robot.model.body_mass[body] *= MASS_FACTOR
        return robot

    results = [check_robot(standard_sources(["panda"])[0], SAMPLES, 0).to_json()]
    with monkeypatch.context() as m:
        m.setattr(engines, "load_mujoco", heavier_link)
        results.append(check_robot(RobotSource(ROBOT_NAME, str(good)), SAMPLES, 0).to_json())
    # Without the inertia fix, MuJoCo's refusal makes this one an error row.
    refused = check_robot(RobotSource(ROBOT_NAME + "-2", str(bad)), SAMPLES, 0, fix_inertias=False)
    results.append(refused.to_json())
    return results_document(results, 0, SAMPLES, "pytest small report")
