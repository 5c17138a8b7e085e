<mujoco model="inertia_geoms">
  <!-- Mass from geoms (auto: bodies without <inertial>) and from <inertial>. -->
  <compiler inertiafromgeom="auto" inertiagrouprange="0 3"/>
  <worldbody>
    <body name="geoms">
      <joint name="j0" axis="0 0 1"/>
      <geom type="sphere" size="0.1" pos="0.1 0 0"/>
      <geom type="capsule" fromto="0 0 0 0 0.3 0.2" size="0.05" density="500"/>
      <geom type="cylinder" fromto="0.1 0.1 0 0.1 0.1 -0.3" size="0.04" mass="2"/>
      <geom type="box" fromto="0 0 0 0.2 0 0" size="0.02 0.03" density="2000"/>
      <geom type="ellipsoid" fromto="0 0 0 0 0 0.1" size="0.05 0.06" quat="1 0 0 0"/>
      <geom type="box" size="0.1 0.1 0.1" group="4"/>
      <geom type="sphere" size="0.2" density="0"/>
      <body name="shells" pos="0.5 0 0">
        <joint name="j1" axis="1 0 0"/>
        <geom type="sphere" size="0.1" shellinertia="true" density="3"/>
        <geom type="box" size="0.1 0.2 0.3" pos="0 0.1 0" shellinertia="true" density="2"/>
        <body name="explicit" pos="0 0.5 0">
          <joint name="j2" axis="0 1 0"/>
          <inertial mass="1.5" pos="0.1 0.2 0.3" quat="0.8 0.2 0.3 0.1" diaginertia="0.01 0.02 0.025"/>
          <geom type="sphere" size="1"/>
          <body name="full" pos="0 0 0.4">
            <joint name="j3" axis="1 1 1"/>
            <inertial mass="0.7" pos="0 0.1 0" fullinertia="0.03 0.04 0.05 0.001 -0.002 0.003"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
</mujoco>
