<mujoco model="free_joint_type">
  <default><joint armature="0.3"/></default>
  <worldbody>
    <body name="ball_body" pos="0 0 1">
      <joint name="free" type="free"/>
      <geom type="sphere" size="0.1"/>
      <body name="arm" pos="0.1 0 0">
        <joint name="elbow" axis="0 0 1"/>
        <geom type="capsule" fromto="0 0 0 0.3 0 0" size="0.02"/>
      </body>
    </body>
  </worldbody>
</mujoco>
