<mujoco model="ball">
  <!-- fixed base: ball joints, one alone and one after a slide in the same body -->
  <worldbody>
    <body name="upper" pos="0 0 1">
      <joint name="shoulder" type="ball" armature="0.03"/>
      <inertial pos="0 0 -0.2" quat="0.7 0.1 0.6 0.2" mass="2" diaginertia="0.05 0.04 0.02"/>
      <body name="lower" pos="0.05 0 -0.4" quat="0.96 0 0.28 0">
        <joint name="extend" type="slide" axis="0 0.6 0.8"/>
        <joint name="wrist" type="ball"/>
        <inertial pos="0.02 0.01 -0.15" mass="1" fullinertia="0.02 0.025 0.01 0.001 -0.002 0.0005"/>
      </body>
    </body>
  </worldbody>
</mujoco>
