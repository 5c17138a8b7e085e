<mujoco model="frames_radian">
  <!-- Radians and an eulerseq mixing moving (lower case) and fixed (upper case) axes. -->
  <compiler angle="radian" eulerseq="zXy"/>
  <worldbody>
    <body name="a" euler="0.3 -0.4 1.1" pos="0.1 0.2 0.3">
      <joint name="ja" axis="0.2 0.3 1" pos="0.1 0 0" ref="0.4" range="-1 1"/>
      <geom type="box" size="0.1 0.05 0.02" euler="0.5 0.1 -0.2"/>
      <body name="b" axisangle="1 1 0 0.7" pos="0 0 0.2">
        <joint name="jb" type="slide" axis="0 1 1" ref="-0.1"/>
        <joint name="jc" axis="1 0 0" pos="0 0.1 0.1"/>
        <joint name="jd" axis="0 0 1" pos="0.2 0 0"/>
        <geom type="capsule" size="0.03 0.15" euler="1 0 0.5"/>
      </body>
    </body>
  </worldbody>
</mujoco>
