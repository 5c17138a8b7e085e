<mujoco model="free_ball">
  <!-- one joint per body (no Pinocchio composite): a free root, ball, hinge and slide
       children, unaligned axes and armature; inertias from geoms -->
  <worldbody>
    <body name="base" pos="0 0 1" quat="0.9 0 0.1 0.3">
      <freejoint name="root"/>
      <geom type="box" size="0.2 0.1 0.05" density="800"/>
      <body name="upper" pos="0.2 0 0">
        <joint name="shoulder" type="ball" armature="0.02"/>
        <geom type="capsule" fromto="0 0 0 0.05 0 -0.3" size="0.03"/>
        <body name="lower" pos="0.05 0 -0.3" euler="10 0 20">
          <joint name="elbow" type="hinge" axis="0.3 1 0.2"/>
          <geom type="cylinder" fromto="0 0 0 0.25 0.02 0" size="0.02"/>
          <body name="tip" pos="0.25 0.02 0">
            <joint name="tip_slide" type="slide" axis="1 0 0" armature="0.01"/>
            <geom type="sphere" pos="0.02 0.01 -0.02" size="0.04" mass="0.3"/>
          </body>
        </body>
      </body>
      <body name="tail" pos="-0.2 0.1 0" euler="0 0 30">
        <joint name="tail_ball" type="ball"/>
        <geom type="ellipsoid" pos="0.1 0 0" size="0.1 0.03 0.02"/>
      </body>
    </body>
  </worldbody>
</mujoco>
