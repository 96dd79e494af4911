<!-- The D435 body 1 m above a floor, looking at a box 1.5 m in front of it. -->
<mujoco model="d435 scene">
  <include file="d435.xml"/>

  <statistic center="0.5 0 0" extent="1.5"/>

  <visual>
    <headlight diffuse="0.5 0.5 0.5" ambient="0.3 0.3 0.3" specular="0 0 0"/>
  </visual>

  <asset>
    <texture type="2d" name="grid" builtin="checker" mark="edge" rgb1="0.55 0.55 0.55"
             rgb2="0.5 0.5 0.5" markrgb="0.7 0.7 0.7" width="300" height="300"/>
    <material name="grid" texture="grid" texrepeat="5 5" texuniform="true"/>
  </asset>

  <worldbody>
    <light pos="0 0 2" dir="0 0 -1" directional="true"/>
    <geom name="floor" type="plane" pos="0 0 -1" size="0 0 0.05" material="grid"/>
    <geom name="target" type="box" pos="1.5 0 -0.5" size="0.2 0.4 0.5" rgba="0.8 0.4 0.2 1"/>
  </worldbody>
</mujoco>
