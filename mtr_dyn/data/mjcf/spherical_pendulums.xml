<!-- Two spherical (ball-joint) pendulums in series, then a hinge: the model of the
     lecture's spherical wrist idea with 3-dof joints. Shipped with mtr_dyn so that
     the default report and the fault table have ball joints (no standard MJCF model
     of gymnasium or dm_control has one). Inertias are explicit and not diagonal in
     the body frame, armature on every dof, and the joint anchors are off the body
     origins, so that a frame or convention slip cannot cancel. -->
<mujoco model="spherical_pendulums">
  <compiler angle="radian"/>
  <option gravity="0 0 -9.81"/>
  <worldbody>
    <body name="upper" pos="0 0 1.5" quat="0.9238795 0.3826834 0 0">
      <joint name="shoulder" type="ball" pos="0 0 0.05" armature="0.01"/>
      <inertial pos="0.02 -0.01 -0.25" quat="0.95 0.1 0.2 0.2" mass="2.0"
                diaginertia="0.05 0.04 0.01"/>
      <body name="lower" pos="0.03 0 -0.5" euler="0.2 -0.1 0.3">
        <joint name="elbow" type="ball" pos="0 0.02 0" armature="0.005"/>
        <inertial pos="0 0.01 -0.2" mass="1.2" fullinertia="0.02 0.025 0.01 0.001 -0.002 0.0015"/>
        <body name="hand" pos="0 0 -0.4" axisangle="0.6 0.8 0 0.7">
          <joint name="wrist" type="hinge" axis="0 0 1" armature="0.002"/>
          <inertial pos="0.01 0 -0.05" mass="0.4" diaginertia="0.002 0.0015 0.001"/>
        </body>
      </body>
    </body>
  </worldbody>
</mujoco>
