<!-- The pedestrian puppet on a floor with a light, in its `stand` keyframe. -->
<mujoco model="pedestrian scene">
  <include file="pedestrian.xml"/>

  <statistic center="0 0 0.9" extent="1.6"/>

  <visual>
    <headlight diffuse="0.5 0.5 0.5" ambient="0.3 0.3 0.3" specular="0 0 0"/>
    <global azimuth="150" elevation="-15"/>
  </visual>

  <asset>
    <texture type="skybox" builtin="gradient" rgb1="0.9 0.9 0.92" rgb2="0.6 0.62 0.66"
             width="256" height="256"/>
    <texture type="2d" name="grid" builtin="checker" mark="edge" rgb1="0.55 0.55 0.55"
             rgb2="0.5 0.5 0.5" markrgb="0.7 0.7 0.7" width="300" height="300"/>
    <material name="grid" texture="grid" texrepeat="5 5" texuniform="true" reflectance="0.05"/>
  </asset>

  <worldbody>
    <light pos="1.5 -1.5 3" dir="-0.4 0.4 -1" directional="true" diffuse="0.7 0.7 0.7"/>
    <geom name="floor" type="plane" size="0 0 0.05" material="grid"/>
  </worldbody>
</mujoco>
