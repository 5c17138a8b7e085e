<mujoco model="defaults">
  <!-- main default, nested classes, childclass on bodies and frames, class overrides. -->
  <default>
    <joint armature="0.1" damping="0.2" axis="0 1 0"/>
    <geom type="capsule" size="0.05 0.2" density="800"/>
    <default class="heavy">
      <geom density="3000"/>
      <joint armature="0.5"/>
      <default class="heavy_box">
        <geom type="box" size="0.1 0.1 0.2"/>
        <joint type="slide" axis="1 0 0"/>
      </default>
    </default>
    <default class="light">
      <geom type="sphere" size="0.07" density="100"/>
      <joint axis="0 0 1" range="-30 30"/>
    </default>
  </default>
  <worldbody>
    <body name="root">
      <joint name="r"/>
      <geom/>
      <body name="child" pos="0 0 0.4" childclass="heavy">
        <joint name="c"/>
        <geom/>
        <geom class="heavy_box" pos="0.1 0 0"/>
        <body name="grandchild" pos="0 0 0.4">
          <joint name="g" class="heavy_box"/>
          <geom class="light"/>
          <frame childclass="light">
            <body name="leaf" pos="0.2 0 0">
              <joint name="l"/>
              <geom/>
            </body>
          </frame>
        </body>
      </body>
    </body>
  </worldbody>
</mujoco>
