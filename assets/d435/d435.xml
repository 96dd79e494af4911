<!--
  Intel RealSense D435-shaped body (90 x 25 x 25 mm). Body frame: x forward (out of the lens
  face), y left, z up. The origin is the depth origin (the left IR imager), as in librealsense.
  Cameras look along the body's +x with image-up = body +z (a MuJoCo camera looks along its own
  -z with +y up, hence xyaxes="0 -1 0 0 0 1"). fovy is the depth vertical FOV; the camera
  module may override it at runtime.
-->
<mujoco model="d435">
  <compiler angle="radian"/>

  <asset>
    <material name="d435_aluminium" rgba="0.62 0.63 0.66 1" specular="0.5" shininess="0.6"/>
    <material name="d435_glass" rgba="0.03 0.03 0.04 1" specular="0.9" shininess="0.9"/>
    <material name="d435_projector" rgba="0.25 0.08 0.08 1" specular="0.9" shininess="0.9"/>
  </asset>

  <default>
    <default class="d435">
      <geom contype="0" conaffinity="0" group="2" density="0"/>
      <site group="4" size="0.004"/>
    </default>
  </default>

  <worldbody>
    <body name="d435" childclass="d435">
      <geom name="d435_housing" type="box" pos="-0.0135 -0.0175 0" size="0.0125 0.045 0.0125"
            material="d435_aluminium"/>
      <!-- Front face at x = -0.001. Lens discs, from the camera's left (+y) to its right. -->
      <geom name="d435_rgb_lens" type="cylinder" pos="-0.0005 0.015 0" zaxis="1 0 0"
            size="0.0045 0.0006" material="d435_glass"/>
      <geom name="d435_left_ir_lens" type="cylinder" pos="-0.0005 0 0" zaxis="1 0 0"
            size="0.0045 0.0006" material="d435_glass"/>
      <geom name="d435_projector_lens" type="cylinder" pos="-0.0005 -0.025 0" zaxis="1 0 0"
            size="0.0035 0.0006" material="d435_projector"/>
      <geom name="d435_right_ir_lens" type="cylinder" pos="-0.0005 -0.05 0" zaxis="1 0 0"
            size="0.0045 0.0006" material="d435_glass"/>
      <camera name="d435_depth" pos="0 0 0" xyaxes="0 -1 0 0 0 1" fovy="58"/>
      <camera name="d435_color" pos="0 0.015 0" xyaxes="0 -1 0 0 0 1" fovy="58"/>
      <site name="d435_tripod" pos="-0.0135 -0.0175 -0.0125"/>
    </body>
  </worldbody>
</mujoco>
