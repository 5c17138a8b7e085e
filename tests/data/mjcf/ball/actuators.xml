<mujoco model="actuators">
  <!-- Actuator armature (reflected rotor inertia) enters D as armature * gear²; the one
       actuator default per class is shared by every actuator tag (last written wins). -->
  <default>
    <motor armature="0.4"/>
    <default class="geared"><position armature="0.2" gear="3"/></default>
  </default>
  <worldbody>
    <body name="a"><joint name="ja" armature="0.1"/><geom size="0.1"/>
      <body name="b" pos="0 0 0.3"><joint name="jb" type="slide" axis="1 0 0"/><geom size="0.1"/>
        <body name="c" pos="0 0 0.3"><joint name="jc" type="ball"/><geom size="0.1"/></body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor joint="ja" gear="2"/>
    <general joint="jb" class="geared"/>
    <velocity joint="jb" armature="0.05"/>
    <motor joint="jc" armature="0"/>
    <motor name="no_armature" joint="jc" armature="0" gear="1 0 0"/>
  </actuator>
</mujoco>
