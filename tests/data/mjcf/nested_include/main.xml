<mujoco model="nested_include">
  <!-- parts/a.xml includes b.xml: not in this folder, so MuJoCo takes parts/b.xml. -->
  <worldbody><include file="parts/a.xml"/></worldbody>
</mujoco>
