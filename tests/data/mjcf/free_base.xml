<mujoco model="free_base">
  <!-- A floating base (freejoint), a static body beside it, legs with armature. -->
  <default><joint armature="0.2"/></default>
  <worldbody>
    <geom type="plane" size="5 5 0.1"/>
    <body name="post" pos="2 0 0"><geom type="box" size="0.1 0.1 1"/></body>
    <body name="torso" pos="0.1 0.2 1" quat="0.9 0 0.2 0.1">
      <freejoint name="root"/>
      <geom type="box" size="0.2 0.1 0.05"/>
      <body name="leg" pos="0.2 0 0">
        <joint name="hip" axis="0 1 0" pos="0 0 0.05"/>
        <geom type="capsule" fromto="0 0 0 0 0 -0.4" size="0.03"/>
      </body>
    </body>
  </worldbody>
</mujoco>
