<mujoco model="frames_degree">
  <!-- Every orientation form, hinge anchors off the body origin, refs, several joints in
       one body, a <frame>, welded bodies and sites. Angles in degrees, eulerseq xyz. -->
  <option gravity="0.1 -0.2 -9.7"/>
  <worldbody>
    <site name="world_site" pos="0.1 0 0"/>
    <body name="base" pos="0 0 0.5" euler="10 20 30">
      <joint name="j_slide" type="slide" axis="1 1 0" ref="0.2" range="-1 1"/>
      <joint name="j_hinge" type="hinge" axis="0 1 0" pos="0.1 0.2 0.3" ref="15" range="-90 90"/>
      <geom type="box" size="0.1 0.2 0.05"/>
      <site name="base_site" pos="0 0.1 0" quat="0.9 0.1 0 0.3"/>
      <site name="fromto_site" type="capsule" fromto="0 0 0 0.1 -0.2 0.3" size="0.01"/>
      <body name="upper" pos="0.2 0 0.1" quat="0.5 0.5 -0.5 0.5">
        <joint name="j_upper" axis="1 0 0" pos="0 0.05 0" armature="0.3" damping="0.5"/>
        <geom type="capsule" fromto="0 0 0 0.3 0.1 0" size="0.04"/>
        <body name="welded" pos="0.3 0.1 0" axisangle="0 0 1 45">
          <geom type="sphere" size="0.06" pos="0.02 0 0"/>
          <body name="lower" xyaxes="0 1 0 -1 0 0.2">
            <joint name="j_lower" axis="0 0 1" pos="0.1 0 0.2"/>
            <geom type="cylinder" size="0.03 0.1" pos="0 0 0.1" zaxis="1 0 1"/>
          </body>
        </body>
      </body>
      <frame pos="0 -0.1 0" euler="0 0 90">
        <body name="in_frame" pos="0.1 0 0">
          <joint name="j_frame" axis="0 1 0"/>
          <geom type="ellipsoid" size="0.05 0.08 0.1" euler="30 0 0"/>
          <site name="frame_site" pos="0 0 0.1"/>
        </body>
      </frame>
    </body>
    <body name="second_tree" pos="1 0 0" zaxis="0 0 -1">
      <joint name="j_second" axis="1 0 0" pos="0 0 0.3"/>
      <geom type="box" size="0.1 0.1 0.1"/>
    </body>
  </worldbody>
</mujoco>
