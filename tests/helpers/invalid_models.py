"""Hand-made models no rigid body has, for the tests of invalid models (the check, the
pre-commit hook, the pytest plugin)."""

from __future__ import annotations

#: A two-link arm whose upper link breaks the triangle inequality of its principal
#: moments (0.01 + 0.01 < 0.05 kg m²). MuJoCo refuses it; with --fix-inertias (the
#: default) the raw inertias are written back and the engines agree: the model is
#: still invalid.
TRIANGLE_URDF = """<?xml version="1.0"?>
<robot name="bad_rod">
  <link name="base"/>
  <link name="upper">
    <inertial><origin xyz="0 0 0.2"/><mass value="2.0"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.05"/></inertial>
  </link>
  <link name="fore">
    <inertial><origin xyz="0.1 0 0.15"/><mass value="1.0"/>
      <inertia ixx="0.01" ixy="0.001" ixz="0" iyy="0.012" iyz="0" izz="0.003"/></inertial>
  </link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="upper"/>
    <origin xyz="0 0 0.1"/><axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="10" velocity="5"/></joint>
  <joint name="j2" type="revolute"><parent link="upper"/><child link="fore"/>
    <origin xyz="0 0 0.4"/><axis xyz="1 0 0"/>
    <limit lower="-3" upper="3" effort="10" velocity="5"/></joint>
</robot>
"""
