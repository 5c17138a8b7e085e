<mujoco><worldbody><include file="/etc/passwd"/></worldbody></mujoco>
