<!--
  The example lobby (lobby.xml already holds its floor, ceiling and lights) with an overview
  camera. Without a robot or pedestrians: sim.world composes those at runtime.
-->
<mujoco model="lobby scene">
  <include file="lobby.xml"/>

  <worldbody>
    <camera name="overview" mode="targetbody" target="exhibit_table" pos="6 0.4 2.8"/>
  </worldbody>
</mujoco>
