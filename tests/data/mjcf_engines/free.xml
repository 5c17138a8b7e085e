<mujoco model="free">
  <!-- a free root with hinge, slide and ball children; inertias from geoms -->
  <worldbody>
    <body name="base" pos="0 0 1" quat="0.9 0 0.1 0.3">
      <freejoint name="root"/>
      <geom type="box" size="0.2 0.1 0.05" density="800"/>
      <body name="leg" pos="0.2 0 0">
        <joint name="hip" type="hinge" axis="0 1 0" armature="0.05"/>
        <joint name="knee_slide" type="slide" axis="0 0 1"/>
        <geom type="capsule" fromto="0 0 0 0 0 -0.3" size="0.03"/>
        <body name="foot" pos="0 0 -0.3">
          <joint name="ankle" type="ball"/>
          <geom type="sphere" pos="0.02 0 -0.02" size="0.04" mass="0.3"/>
        </body>
      </body>
      <body name="arm" pos="-0.2 0.1 0" euler="0 0 30">
        <joint name="arm_h" type="hinge" axis="1 0 0"/>
        <geom type="cylinder" fromto="0 0 0 0.3 0 0" size="0.02"/>
        <geom type="ellipsoid" pos="0.3 0 0" size="0.05 0.03 0.02"/>
      </body>
    </body>
  </worldbody>
</mujoco>
