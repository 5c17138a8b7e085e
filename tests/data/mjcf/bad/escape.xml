<mujoco><worldbody><include file="../frames_degree.xml"/></worldbody></mujoco>
