<mujoco>
  <body name="link1" pos="0 0 0.1">
    <joint name="a1"/>
    <geom type="capsule" fromto="0 0 0 0 0 0.3" size="0.03"/>
    <body name="link2" pos="0 0 0.3">
      <joint name="a2" axis="0 1 0"/>
      <geom type="box" size="0.02 0.02 0.15" pos="0 0 0.15"/>
    </body>
  </body>
</mujoco>
