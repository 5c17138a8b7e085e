<mujoco model="includes">
  <include file="parts/defaults.xml"/>
  <worldbody>
    <include file="parts/arm.xml"/>
  </worldbody>
</mujoco>
