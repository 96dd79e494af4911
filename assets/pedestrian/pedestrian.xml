<!--
  Kinematic pedestrian puppet, nominal 1.75 m (see README.md for the proportions).
  Body frame: x forward, y left, z up. Hinge angles: positive = flexion, turn left, look down.
  The puppet never collides (contype/conaffinity 0); its qpos is written, then mj_forward runs.
  gravcomp keeps it floating if a world steps physics between writes.
-->
<mujoco model="pedestrian">
  <compiler angle="radian" autolimits="true"/>

  <asset>
    <material name="matte" rgba="1 1 1 1" specular="0.08" shininess="0.1"/>
  </asset>

  <default>
    <default class="pedestrian">
      <geom contype="0" conaffinity="0" group="1" material="matte" density="985"/>
      <joint type="hinge" limited="false" damping="1" armature="0.01"/>
      <site group="4" size="0.01" rgba="1 0.2 0.2 1"/>
      <default class="skin">
        <geom rgba="0.86 0.68 0.55 1"/>
      </default>
      <default class="hair">
        <geom rgba="0.15 0.10 0.06 1"/>
      </default>
      <default class="shirt">
        <geom rgba="0.25 0.38 0.62 1"/>
      </default>
      <default class="trousers">
        <geom rgba="0.18 0.18 0.22 1"/>
      </default>
      <default class="shoes">
        <geom rgba="0.08 0.06 0.05 1"/>
      </default>
      <default class="eye">
        <geom rgba="0.08 0.06 0.05 1"/>
      </default>
    </default>
  </default>

  <worldbody>
    <body name="pelvis" pos="0 0 0.93" childclass="pedestrian" gravcomp="1">
      <freejoint name="root"/>
      <geom name="pelvis" class="trousers" type="ellipsoid" pos="0 0 0.03" size="0.11 0.155 0.10"/>
      <site name="pelvis_center" pos="0 0 0"/>

      <body name="torso" pos="0 0 0.10" gravcomp="1">
        <geom name="torso" class="shirt" type="ellipsoid" pos="-0.005 0 0.18"
              size="0.10 0.15 0.23"/>
        <geom name="shoulders" class="shirt" type="capsule" fromto="0 -0.15 0.37 0 0.15 0.37"
              size="0.06"/>
        <site name="chest" pos="0 0 0.25"/>

        <body name="neck" pos="0 0 0.44" gravcomp="1">
          <joint name="neck_yaw_joint" axis="0 0 1" range="-1.4 1.4"/>
          <geom name="neck" class="skin" type="capsule" fromto="0 0 -0.02 0 0 0.08" size="0.045"/>

          <body name="head" pos="0 0 0.08" gravcomp="1">
            <joint name="neck_pitch_joint" axis="0 1 0" range="-0.7 0.9"/>
            <!-- Skin-toned front half, hair over the back and top: a camera can tell them apart. -->
            <geom name="face" class="skin" type="ellipsoid" pos="0.012 0 0.08"
                  size="0.095 0.075 0.11"/>
            <geom name="hair" class="hair" type="ellipsoid" pos="-0.008 0 0.095"
                  size="0.092 0.081 0.105"/>
            <geom name="nose" class="skin" type="ellipsoid" pos="0.105 0 0.072"
                  size="0.016 0.012 0.024"/>
            <geom name="l_eye" class="eye" type="sphere" pos="0.092 0.032 0.10" size="0.012"/>
            <geom name="r_eye" class="eye" type="sphere" pos="0.092 -0.032 0.10" size="0.012"/>
            <site name="head_center" pos="0 0 0.085"/>
            <site name="head_top" pos="-0.008 0 0.20"/>
          </body>
        </body>

        <body name="l_upper_arm" pos="0 0.20 0.37" gravcomp="1">
          <joint name="l_shoulder_joint" axis="0 -1 0" range="-1.0 3.0"/>
          <geom name="l_upper_arm" class="shirt" type="capsule" fromto="0 0 0 0 0 -0.27"
                size="0.045"/>
          <body name="l_forearm" pos="0 0 -0.29" gravcomp="1">
            <joint name="l_elbow_joint" axis="0 -1 0" range="0 2.5"/>
            <geom name="l_forearm" class="shirt" type="capsule" fromto="0 0 -0.01 0 0 -0.23"
                  size="0.037"/>
            <geom name="l_hand" class="skin" type="ellipsoid" pos="0 0 -0.305"
                  size="0.045 0.02 0.07"/>
            <site name="l_hand_center" pos="0 0 -0.305"/>
          </body>
        </body>

        <body name="r_upper_arm" pos="0 -0.20 0.37" gravcomp="1">
          <joint name="r_shoulder_joint" axis="0 -1 0" range="-1.0 3.0"/>
          <geom name="r_upper_arm" class="shirt" type="capsule" fromto="0 0 0 0 0 -0.27"
                size="0.045"/>
          <body name="r_forearm" pos="0 0 -0.29" gravcomp="1">
            <joint name="r_elbow_joint" axis="0 -1 0" range="0 2.5"/>
            <geom name="r_forearm" class="shirt" type="capsule" fromto="0 0 -0.01 0 0 -0.23"
                  size="0.037"/>
            <geom name="r_hand" class="skin" type="ellipsoid" pos="0 0 -0.305"
                  size="0.045 0.02 0.07"/>
            <site name="r_hand_center" pos="0 0 -0.305"/>
          </body>
        </body>
      </body>

      <body name="l_thigh" pos="0 0.09 0" gravcomp="1">
        <joint name="l_hip_joint" axis="0 -1 0" range="-0.6 2.0"/>
        <geom name="l_thigh" class="trousers" type="capsule" fromto="0 0 -0.03 0 0 -0.40"
              size="0.075"/>
        <body name="l_shin" pos="0 0 -0.43" gravcomp="1">
          <joint name="l_knee_joint" axis="0 1 0" range="0 2.4"/>
          <geom name="l_shin" class="trousers" type="capsule" fromto="0 0 -0.01 0 0 -0.38"
                size="0.056"/>
          <site name="l_knee" pos="0 0 0"/>
          <body name="l_foot" pos="0 0 -0.43" gravcomp="1">
            <joint name="l_ankle_joint" axis="0 -1 0" range="-0.8 0.6"/>
            <geom name="l_foot" class="shoes" type="box" pos="0.045 0 -0.035"
                  size="0.13 0.047 0.035"/>
            <site name="l_foot_center" pos="0.045 0 -0.035"/>
          </body>
        </body>
      </body>

      <body name="r_thigh" pos="0 -0.09 0" gravcomp="1">
        <joint name="r_hip_joint" axis="0 -1 0" range="-0.6 2.0"/>
        <geom name="r_thigh" class="trousers" type="capsule" fromto="0 0 -0.03 0 0 -0.40"
              size="0.075"/>
        <body name="r_shin" pos="0 0 -0.43" gravcomp="1">
          <joint name="r_knee_joint" axis="0 1 0" range="0 2.4"/>
          <geom name="r_shin" class="trousers" type="capsule" fromto="0 0 -0.01 0 0 -0.38"
                size="0.056"/>
          <site name="r_knee" pos="0 0 0"/>
          <body name="r_foot" pos="0 0 -0.43" gravcomp="1">
            <joint name="r_ankle_joint" axis="0 -1 0" range="-0.8 0.6"/>
            <geom name="r_foot" class="shoes" type="box" pos="0.045 0 -0.035"
                  size="0.13 0.047 0.035"/>
            <site name="r_foot_center" pos="0.045 0 -0.035"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <keyframe>
    <key name="stand" qpos="0 0 0.93 1 0 0 0  0 0  0 0  0 0  0 0 0  0 0 0"/>
  </keyframe>
</mujoco>
