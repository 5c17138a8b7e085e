<mujoco model="chain">
  <!-- fixed base: unaligned hinge, slide, a body with two joints, armature, inertials -->
  <compiler angle="radian"/>
  <worldbody>
    <body name="link1" pos="0 0 0.5" euler="0.1 0.2 0.3">
      <joint name="j1" type="hinge" axis="0.3 0.5 0.8" armature="0.02"/>
      <inertial pos="0.05 0.01 0.1" mass="1.5" fullinertia="0.03 0.04 0.05 0.001 0.002 0.003"/>
      <body name="link2" pos="0.1 0.2 0.3" quat="0.9 0.1 -0.2 0.3">
        <joint name="j2" type="slide" axis="1 0 0"/>
        <inertial pos="0 0.1 0" quat="0.8 0.3 0.1 0.2" mass="0.7" diaginertia="0.01 0.012 0.015"/>
        <body name="link3" pos="0 0 0.4">
          <joint name="j3a" type="hinge" axis="0 0 1" armature="0.01"/>
          <joint name="j3b" type="slide" axis="0 1 0"/>
          <joint name="j3c" type="hinge" axis="1 0 0" pos="0.05 0.02 0"/>
          <inertial pos="0.2 0 -0.05" mass="0.4" diaginertia="0.004 0.005 0.006"/>
          <body name="tip" pos="0.3 0 0">
            <inertial pos="0 0 0" mass="0.1" diaginertia="0.001 0.001 0.001"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
</mujoco>
