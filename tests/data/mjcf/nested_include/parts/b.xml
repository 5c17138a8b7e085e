<mujoco><body name="b" pos="0 0 1"><joint name="jb" axis="1 0 0"/><geom size="0.1"/></body></mujoco>
