<mujoco><worldbody><include file="part.xml"/></worldbody></mujoco>
