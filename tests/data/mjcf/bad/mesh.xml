<mujoco>
  <asset><mesh name="m" file="m.stl"/></asset>
  <worldbody><body name="arm"><joint name="j"/><geom name="shell" type="mesh" mesh="m"/></body></worldbody>
</mujoco>
