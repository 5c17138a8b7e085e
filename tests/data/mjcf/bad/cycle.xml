<mujoco><include file="cycle.xml"/></mujoco>
