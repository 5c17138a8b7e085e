<mujoco model="ball_free">
  <!-- A floating base carrying a ball joint and a hinge after it. -->
  <compiler angle="radian"/>
  <worldbody>
    <body name="pelvis" pos="0 0 1">
      <freejoint name="root"/>
      <geom type="sphere" size="0.1"/>
      <body name="thigh" pos="0 0.1 -0.1" euler="0.2 0.1 0">
        <joint name="hip" type="ball" armature="0.05"/>
        <geom type="capsule" fromto="0 0 0 0 0 -0.4" size="0.05"/>
        <body name="shin" pos="0 0 -0.4">
          <joint name="knee" axis="0 1 0" pos="0 0 0.01" ref="0.3"/>
          <geom type="capsule" fromto="0 0 0 0 0 -0.4" size="0.04"/>
        </body>
      </body>
    </body>
  </worldbody>
</mujoco>
