<mujoco>
  <default>
    <joint axis="1 0 0" armature="0.05"/>
    <geom density="1200"/>
  </default>
</mujoco>
