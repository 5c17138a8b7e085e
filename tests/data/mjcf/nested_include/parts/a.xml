<mujoco><body name="a"><joint name="ja"/><geom size="0.1"/><include file="b.xml"/></body></mujoco>
