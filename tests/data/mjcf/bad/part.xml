<mujoco>
  <body name="b"><joint name="j" axis="0 0 x"/><geom size="0.1"/></body>
</mujoco>
