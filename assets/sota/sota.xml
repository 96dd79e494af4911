<mujoco model="sota">
  <!--
    A Sota-like desktop humanoid (Vstone Sota), derived from the kinematics in
    shared/REFERENCE.md section 2; see README.md. Model frame: x forward (the robot faces +x),
    y left, z up; origin at the centre of the base's underside. Meshes come from
    assets/tools/make_meshes.py.
  -->
  <compiler angle="radian" meshdir="meshes" autolimits="true"/>

  <default>
    <default class="sota">
      <joint damping="0.06" armature="0.0005" frictionloss="0.0005"/>
      <position kp="1.2" forcerange="-1 1"/>
      <default class="visual">
        <geom type="mesh" contype="0" conaffinity="0" group="2" density="0" material="white"/>
      </default>
      <default class="collision">
        <!-- contype 2 / conaffinity 1: touches the world (contype 1) but never itself. -->
        <geom group="3" contype="2" conaffinity="1" density="0" condim="3"/>
      </default>
      <default class="led">
        <geom contype="0" conaffinity="0" group="2" density="0"/>
      </default>
      <default class="yaw_body">
        <joint axis="0 0 1" range="-1.077 1.077" damping="0.12"/>
        <position kp="2.5" ctrlrange="-1.077 1.077"/>
      </default>
      <default class="head">
        <joint damping="0.08"/>
        <position kp="1.8"/>
      </default>
    </default>
  </default>

  <asset>
    <material name="white" rgba="0.93 0.93 0.91 1" specular="0.3" shininess="0.5"/>
    <material name="grey" rgba="0.55 0.56 0.58 1" specular="0.2"/>
    <material name="face" rgba="0.12 0.12 0.14 1" specular="0.6" shininess="0.8"/>
    <mesh name="base" file="base.obj"/>
    <mesh name="torso" file="torso.obj"/>
    <mesh name="neck" file="neck.obj"/>
    <mesh name="head" file="head.obj"/>
    <mesh name="face" file="face.obj"/>
    <mesh name="upper_arm" file="upper_arm.obj"/>
    <mesh name="lower_arm" file="lower_arm.obj"/>
  </asset>

  <worldbody>
    <body name="base" childclass="sota">
      <inertial pos="0 0 0.0025" mass="0.1" diaginertia="5e-5 5e-5 1e-4"/>
      <geom name="base_visual" class="visual" mesh="base" material="grey"/>
      <geom name="base_collision" class="collision" type="cylinder" size="0.046 0.0025"
            pos="0 0 0.0025"/>
      <body name="torso" pos="0 0 0.005">
        <inertial pos="0 0 0.07" mass="0.35" diaginertia="1e-3 1e-3 3.8e-4"/>
        <joint name="body_yaw_joint" class="yaw_body"/>
        <geom name="torso_visual" class="visual" mesh="torso"/>
        <geom name="neck_visual" class="visual" mesh="neck" material="grey"/>
        <geom name="torso_collision" class="collision" type="cylinder" size="0.042 0.08"
              pos="0 0 0.08"/>
        <body name="l_upper_arm" pos="0 0.039 0.1415" gravcomp="1">
          <inertial pos="0.0195 0.0113 0" quat="0.965926 0 0 0.258819" mass="0.02"
                    diaginertia="1e-6 5e-6 5e-6"/>
          <joint name="l_shoulder_joint" axis="0 -1 0" range="-2.618 1.745"/>
          <geom name="l_upper_arm_visual" class="visual" mesh="upper_arm"
                quat="0.965926 0 0 0.258819"/>
          <geom name="l_upper_arm_collision" class="collision" type="capsule" size="0.01"
                fromto="0 0 0 0.03897 0.0225 0"/>
          <body name="l_lower_arm" pos="0.03897 0.0225 0" gravcomp="1">
            <inertial pos="0.025 0.0144 0" quat="0.965926 0 0 0.258819" mass="0.02"
                      diaginertia="1e-6 6e-6 6e-6"/>
            <joint name="l_elbow_joint" axis="-0.3292 0.6258 0.7071" range="-1.745 1.222"/>
            <geom name="l_lower_arm_visual" class="visual" mesh="lower_arm"
                  quat="0.965926 0 0 0.258819"/>
            <geom name="l_lower_arm_collision" class="collision" type="capsule" size="0.01"
                  fromto="0 0 0 0.0433 0.025 0"/>
            <site name="l_hand" pos="0.0433 0.025 0" size="0.004" group="5"/>
          </body>
        </body>
        <body name="r_upper_arm" pos="0 -0.039 0.1415" gravcomp="1">
          <inertial pos="0.0195 -0.0113 0" quat="0.965926 0 0 -0.258819" mass="0.02"
                    diaginertia="1e-6 5e-6 5e-6"/>
          <joint name="r_shoulder_joint" axis="0 1 0" range="-1.745 2.618"/>
          <geom name="r_upper_arm_visual" class="visual" mesh="upper_arm"
                quat="0.965926 0 0 -0.258819"/>
          <geom name="r_upper_arm_collision" class="collision" type="capsule" size="0.01"
                fromto="0 0 0 0.03897 -0.0225 0"/>
          <body name="r_lower_arm" pos="0.03897 -0.0225 0" gravcomp="1">
            <inertial pos="0.025 -0.0144 0" quat="0.965926 0 0 -0.258819" mass="0.02"
                      diaginertia="1e-6 6e-6 6e-6"/>
            <joint name="r_elbow_joint" axis="-0.3292 -0.6258 0.7071" range="-1.222 1.745"/>
            <geom name="r_lower_arm_visual" class="visual" mesh="lower_arm"
                  quat="0.965926 0 0 -0.258819"/>
            <geom name="r_lower_arm_collision" class="collision" type="capsule" size="0.01"
                  fromto="0 0 0 0.0433 -0.025 0"/>
            <site name="r_hand" pos="0.0433 -0.025 0" size="0.004" group="5"/>
          </body>
        </body>
        <body name="head" pos="0 0 0.190" gravcomp="1">
          <inertial pos="0 0 0.045" mass="0.2" diaginertia="2.2e-4 1.8e-4 2.4e-4"/>
          <joint name="head_yaw_joint" class="head" axis="0 0 1" range="-1.496 1.496"/>
          <joint name="head_pitch_joint" class="head" axis="0 1 0" range="-0.5 0.5"/>
          <joint name="head_roll_joint" class="head" axis="1 0 0" range="-1.496 1.496"/>
          <geom name="head_visual" class="visual" mesh="head"/>
          <geom name="face_visual" class="visual" mesh="face" material="face"
                pos="0.042 0 0.047"/>
          <geom name="l_eye_led" class="led" type="cylinder" size="0.011 0.0012"
                pos="0.0435 0.022 0.052" quat="0.707107 0 0.707107 0" rgba="0.55 0.8 1 1"/>
          <geom name="r_eye_led" class="led" type="cylinder" size="0.011 0.0012"
                pos="0.0435 -0.022 0.052" quat="0.707107 0 0.707107 0" rgba="0.55 0.8 1 1"/>
          <geom name="mouth_led" class="led" type="box" size="0.001 0.009 0.0022"
                pos="0.0435 0 0.027" rgba="0.05 0.05 0.05 1"/>
          <geom name="head_collision" class="collision" type="ellipsoid"
                size="0.05 0.06 0.045" pos="0 0 0.045"/>
          <site name="head_gaze" pos="0.044 0 0.052" size="0.004" group="5"/>
          <camera name="head_camera" pos="0.0445 0 0.074" xyaxes="0 -1 0 0 0 1" fovy="60"/>
        </body>
      </body>
    </body>
  </worldbody>

  <actuator>
    <position name="body_yaw" class="yaw_body" joint="body_yaw_joint"/>
    <position name="l_shoulder" class="sota" joint="l_shoulder_joint" ctrlrange="-2.618 1.745"/>
    <position name="l_elbow" class="sota" joint="l_elbow_joint" ctrlrange="-1.745 1.222"/>
    <position name="r_shoulder" class="sota" joint="r_shoulder_joint" ctrlrange="-1.745 2.618"/>
    <position name="r_elbow" class="sota" joint="r_elbow_joint" ctrlrange="-1.222 1.745"/>
    <position name="head_yaw" class="head" joint="head_yaw_joint" ctrlrange="-1.496 1.496"/>
    <position name="head_pitch" class="head" joint="head_pitch_joint" ctrlrange="-0.5 0.5"/>
    <position name="head_roll" class="head" joint="head_roll_joint" ctrlrange="-1.496 1.496"/>
  </actuator>

  <keyframe>
    <!-- Arms down: SDK pose {0, -900, 0, 900, 0, 0, 0, 0} in 0.1 degree. -->
    <key name="home" qpos="0 -1.570796 0 1.570796 0 0 0 0"
         ctrl="0 -1.570796 0 1.570796 0 0 0 0"/>
  </keyframe>
</mujoco>
