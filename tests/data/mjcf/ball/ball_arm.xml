<mujoco model="ball_arm">
  <!-- Ball joints: anchors off the body origin, a hinge and a ball in one body, armature. -->
  <worldbody>
    <body name="upper" pos="0 0 1" euler="10 0 20">
      <joint name="shoulder" type="ball" pos="0 0.1 0.05" armature="0.1" damping="0.3" range="0 60"/>
      <geom type="capsule" fromto="0 0 0 0.3 0 0" size="0.04"/>
      <body name="lower" pos="0.3 0 0">
        <joint name="elbow_hinge" axis="0 1 0" pos="0.0 0 0.02"/>
        <joint name="elbow_ball" type="ball" pos="0.05 0 0"/>
        <geom type="box" size="0.1 0.03 0.03" pos="0.1 0 0"/>
      </body>
    </body>
  </worldbody>
</mujoco>
