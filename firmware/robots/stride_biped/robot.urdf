<?xml version="1.0"?>
<!-- stride_biped: 12-DoF biped at COMAN scale (~1.0 m, ~30.5 kg). Numbers, actuators and
     frame conventions are documented in README.md next to this file. Generated from box and
     cylinder shapes: every inertia is that of the shape noted on the link, about its CoM, and
     every link with mass collides with that same shape. -->
<robot name="stride_biped">
  <mujoco>
    <compiler fusestatic="false" discardvisual="true" balanceinertia="false"/>
    <!-- MuJoCo already ignores parent-child pairs. These are one body further apart and overlap
         only because the shapes are coarse (the hip housings reach into the pelvis box, the
         thigh's top face sits on the hip-yaw drive, a pitched and rolled ankle swings the shank's
         lower corners into the sole plate); the real joints are built to move through their
         range without those parts touching. MuJoCo's URDF reader skips this section: the
         simulator carries it into the MJCF it compiles (sim_hal/src/sim_model.cpp). -->
    <contact>
      <exclude body1="pelvis" body2="l_hip_roll_link"/>
      <exclude body1="pelvis" body2="l_thigh"/>
      <exclude body1="l_hip_yaw_link" body2="l_thigh"/>
      <exclude body1="l_shank" body2="l_foot"/>
      <exclude body1="pelvis" body2="r_hip_roll_link"/>
      <exclude body1="pelvis" body2="r_thigh"/>
      <exclude body1="r_hip_yaw_link" body2="r_thigh"/>
      <exclude body1="r_shank" body2="r_foot"/>
    </contact>
  </mujoco>

  <!-- Root frame; the floating joint below becomes a MuJoCo free joint. -->
  <link name="world">
  </link>
  <joint name="floating_base" type="floating">
    <parent link="world"/>
    <child link="pelvis"/>
    <origin xyz="0 0 0.595" rpy="0 0 0"/>
  </joint>

  <!-- Pelvis: box 0.14 x 0.26 x 0.1 m, 3.5 kg (battery, CAN hubs, IMU). -->
  <link name="pelvis">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="3.5"/>
      <inertia ixx="0.0226333" ixy="0" ixz="0" iyy="0.00863333" iyz="0" izz="0.0254333"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.14 0.26 0.1"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.14 0.26 0.1"/></geometry>
    </collision>
  </link>
  <joint name="torso_joint" type="fixed">
    <parent link="pelvis"/>
    <child link="torso"/>
    <origin xyz="0 0 0.05" rpy="0 0 0"/>
  </joint>
  <!-- Torso: box 0.18 x 0.28 x 0.36 m, 12 kg (computer, battery), 39 % of the mass. -->
  <link name="torso">
    <inertial>
      <origin xyz="0 0 0.18" rpy="0 0 0"/>
      <mass value="12"/>
      <inertia ixx="0.208" ixy="0" ixz="0" iyy="0.162" iyz="0" izz="0.1108"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.18" rpy="0 0 0"/>
      <geometry><box size="0.18 0.28 0.36"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.18" rpy="0 0 0"/>
      <geometry><box size="0.18 0.28 0.36"/></geometry>
    </collision>
  </link>
  <joint name="imu_joint" type="fixed">
    <parent link="pelvis"/>
    <child link="imu_link"/>
    <origin xyz="-0.03 0 0.02" rpy="0 0 0"/>
  </joint>
  <!-- IMU frame on the pelvis (massless fixed frame). -->
  <link name="imu_link">
  </link>
  <joint name="head_camera_joint" type="fixed">
    <parent link="torso"/>
    <child link="head_camera"/>
    <origin xyz="0.09 0 0.32" rpy="0 0.35 0"/>
  </joint>
  <!-- Camera frame (x forward, pitched 0.35 rad down), REP 103 body axes. -->
  <link name="head_camera">
  </link>

  <!-- ===================== left leg ===================== -->
  <joint name="l_hip_yaw" type="revolute">
    <parent link="pelvis"/>
    <child link="l_hip_yaw_link"/>
    <origin xyz="0 0.1 -0.03" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.5" upper="0.8" effort="24.8" velocity="40"/>
  </joint>
  <!-- Hip yaw actuator (AK70-10) and bracket: cylinder r 0.045 h 0.05, 0.8 kg. -->
  <link name="l_hip_yaw_link">
    <inertial>
      <origin xyz="0 0 -0.025" rpy="0 0 0"/>
      <mass value="0.8"/>
      <inertia ixx="0.000571667" ixy="0" ixz="0" iyy="0.000571667" iyz="0" izz="0.00081"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.025" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.05"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 -0.025" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.05"/></geometry>
    </collision>
  </link>
  <joint name="l_hip_roll" type="revolute">
    <parent link="l_hip_yaw_link"/>
    <child link="l_hip_roll_link"/>
    <origin xyz="0 0 -0.05" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.4" upper="0.8" effort="120" velocity="5.7"/>
  </joint>
  <!-- Hip roll actuator (AK80-64) and hip-pitch housing: box 0.1 x 0.09 x 0.09, 1 kg. -->
  <link name="l_hip_roll_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1"/>
      <inertia ixx="0.00135" ixy="0" ixz="0" iyy="0.00150833" iyz="0" izz="0.00150833"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.1 0.09 0.09"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.1 0.09 0.09"/></geometry>
    </collision>
  </link>
  <joint name="l_hip_pitch" type="revolute">
    <parent link="l_hip_roll_link"/>
    <child link="l_thigh"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.8" upper="0.6" effort="120" velocity="5.7"/>
  </joint>
  <!-- Thigh with hip-pitch and knee actuators (AK80-64) near the hip: box 0.08 x 0.08 x 0.23, 2.6 kg, CoM 0.09 m below the hip. -->
  <link name="l_thigh">
    <inertial>
      <origin xyz="0 0 -0.09" rpy="0 0 0"/>
      <mass value="2.6"/>
      <inertia ixx="0.0128483" ixy="0" ixz="0" iyy="0.0128483" iyz="0" izz="0.00277333"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.115" rpy="0 0 0"/>
      <geometry><box size="0.08 0.08 0.23"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 -0.115" rpy="0 0 0"/>
      <geometry><box size="0.08 0.08 0.23"/></geometry>
    </collision>
  </link>
  <joint name="l_knee" type="revolute">
    <parent link="l_thigh"/>
    <child link="l_shank"/>
    <origin xyz="0 0 -0.23" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="2.2" effort="120" velocity="5.7"/>
  </joint>
  <!-- Shank with the ankle-pitch actuator (AK80-64) near the knee: box 0.07 x 0.07 x 0.23, 1.8 kg. -->
  <link name="l_shank">
    <inertial>
      <origin xyz="0 0 -0.09" rpy="0 0 0"/>
      <mass value="1.8"/>
      <inertia ixx="0.00867" ixy="0" ixz="0" iyy="0.00867" iyz="0" izz="0.00147"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.115" rpy="0 0 0"/>
      <geometry><box size="0.07 0.07 0.23"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 -0.115" rpy="0 0 0"/>
      <geometry><box size="0.07 0.07 0.23"/></geometry>
    </collision>
  </link>
  <joint name="l_ankle_pitch" type="revolute">
    <parent link="l_shank"/>
    <child link="l_ankle_pitch_link"/>
    <origin xyz="0 0 -0.23" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1" upper="0.8" effort="120" velocity="5.7"/>
  </joint>
  <!-- Ankle cross (pitch/roll axes meet at its origin): box 0.05 m, 0.4 kg. -->
  <link name="l_ankle_pitch_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.4"/>
      <inertia ixx="0.000166667" ixy="0" ixz="0" iyy="0.000166667" iyz="0" izz="0.000166667"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.05 0.05 0.05"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.05 0.05 0.05"/></geometry>
    </collision>
  </link>
  <joint name="l_ankle_roll" type="revolute">
    <parent link="l_ankle_pitch_link"/>
    <child link="l_foot"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.5" upper="0.5" effort="24.8" velocity="40"/>
  </joint>
  <!-- Foot (ankle-roll link, AK70-10 drive, F/T sensor, sole plate): 0.9 kg; sole box 0.22 x 0.11 x 0.025, bottom 0.055 m below the ankle. -->
  <link name="l_foot">
    <inertial>
      <origin xyz="0 0 -0.035" rpy="0 0 0"/>
      <mass value="0.9"/>
      <inertia ixx="0.0010275" ixy="0" ixz="0" iyy="0.00375" iyz="0" izz="0.0045375"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.0425" rpy="0 0 0"/>
      <geometry><box size="0.22 0.11 0.025"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 -0.0425" rpy="0 0 0"/>
      <geometry><box size="0.22 0.11 0.025"/></geometry>
    </collision>
  </link>
  <joint name="l_ft_sensor_joint" type="fixed">
    <parent link="l_foot"/>
    <child link="l_ft_sensor"/>
    <origin xyz="0 0 -0.02" rpy="0 0 0"/>
  </joint>
  <!-- F/T measuring frame on the foot side (wrench the foot/sole receives from the ground, minus the sole plate); see README. -->
  <link name="l_ft_sensor">
  </link>
  <joint name="l_sole_joint" type="fixed">
    <parent link="l_foot"/>
    <child link="l_sole"/>
    <origin xyz="0 0 -0.055" rpy="0 0 0"/>
  </joint>
  <!-- Sole centre, z = 0 on the ground contact plane. -->
  <link name="l_sole">
  </link>

  <!-- ===================== right leg ===================== -->
  <joint name="r_hip_yaw" type="revolute">
    <parent link="pelvis"/>
    <child link="r_hip_yaw_link"/>
    <origin xyz="0 -0.1 -0.03" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.8" upper="0.5" effort="24.8" velocity="40"/>
  </joint>
  <!-- Hip yaw actuator (AK70-10) and bracket: cylinder r 0.045 h 0.05, 0.8 kg. -->
  <link name="r_hip_yaw_link">
    <inertial>
      <origin xyz="0 0 -0.025" rpy="0 0 0"/>
      <mass value="0.8"/>
      <inertia ixx="0.000571667" ixy="0" ixz="0" iyy="0.000571667" iyz="0" izz="0.00081"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.025" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.05"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 -0.025" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.05"/></geometry>
    </collision>
  </link>
  <joint name="r_hip_roll" type="revolute">
    <parent link="r_hip_yaw_link"/>
    <child link="r_hip_roll_link"/>
    <origin xyz="0 0 -0.05" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.8" upper="0.4" effort="120" velocity="5.7"/>
  </joint>
  <!-- Hip roll actuator (AK80-64) and hip-pitch housing: box 0.1 x 0.09 x 0.09, 1 kg. -->
  <link name="r_hip_roll_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1"/>
      <inertia ixx="0.00135" ixy="0" ixz="0" iyy="0.00150833" iyz="0" izz="0.00150833"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.1 0.09 0.09"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.1 0.09 0.09"/></geometry>
    </collision>
  </link>
  <joint name="r_hip_pitch" type="revolute">
    <parent link="r_hip_roll_link"/>
    <child link="r_thigh"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.8" upper="0.6" effort="120" velocity="5.7"/>
  </joint>
  <!-- Thigh with hip-pitch and knee actuators (AK80-64) near the hip: box 0.08 x 0.08 x 0.23, 2.6 kg, CoM 0.09 m below the hip. -->
  <link name="r_thigh">
    <inertial>
      <origin xyz="0 0 -0.09" rpy="0 0 0"/>
      <mass value="2.6"/>
      <inertia ixx="0.0128483" ixy="0" ixz="0" iyy="0.0128483" iyz="0" izz="0.00277333"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.115" rpy="0 0 0"/>
      <geometry><box size="0.08 0.08 0.23"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 -0.115" rpy="0 0 0"/>
      <geometry><box size="0.08 0.08 0.23"/></geometry>
    </collision>
  </link>
  <joint name="r_knee" type="revolute">
    <parent link="r_thigh"/>
    <child link="r_shank"/>
    <origin xyz="0 0 -0.23" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="2.2" effort="120" velocity="5.7"/>
  </joint>
  <!-- Shank with the ankle-pitch actuator (AK80-64) near the knee: box 0.07 x 0.07 x 0.23, 1.8 kg. -->
  <link name="r_shank">
    <inertial>
      <origin xyz="0 0 -0.09" rpy="0 0 0"/>
      <mass value="1.8"/>
      <inertia ixx="0.00867" ixy="0" ixz="0" iyy="0.00867" iyz="0" izz="0.00147"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.115" rpy="0 0 0"/>
      <geometry><box size="0.07 0.07 0.23"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 -0.115" rpy="0 0 0"/>
      <geometry><box size="0.07 0.07 0.23"/></geometry>
    </collision>
  </link>
  <joint name="r_ankle_pitch" type="revolute">
    <parent link="r_shank"/>
    <child link="r_ankle_pitch_link"/>
    <origin xyz="0 0 -0.23" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1" upper="0.8" effort="120" velocity="5.7"/>
  </joint>
  <!-- Ankle cross (pitch/roll axes meet at its origin): box 0.05 m, 0.4 kg. -->
  <link name="r_ankle_pitch_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.4"/>
      <inertia ixx="0.000166667" ixy="0" ixz="0" iyy="0.000166667" iyz="0" izz="0.000166667"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.05 0.05 0.05"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.05 0.05 0.05"/></geometry>
    </collision>
  </link>
  <joint name="r_ankle_roll" type="revolute">
    <parent link="r_ankle_pitch_link"/>
    <child link="r_foot"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.5" upper="0.5" effort="24.8" velocity="40"/>
  </joint>
  <!-- Foot (ankle-roll link, AK70-10 drive, F/T sensor, sole plate): 0.9 kg; sole box 0.22 x 0.11 x 0.025, bottom 0.055 m below the ankle. -->
  <link name="r_foot">
    <inertial>
      <origin xyz="0 0 -0.035" rpy="0 0 0"/>
      <mass value="0.9"/>
      <inertia ixx="0.0010275" ixy="0" ixz="0" iyy="0.00375" iyz="0" izz="0.0045375"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.0425" rpy="0 0 0"/>
      <geometry><box size="0.22 0.11 0.025"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 -0.0425" rpy="0 0 0"/>
      <geometry><box size="0.22 0.11 0.025"/></geometry>
    </collision>
  </link>
  <joint name="r_ft_sensor_joint" type="fixed">
    <parent link="r_foot"/>
    <child link="r_ft_sensor"/>
    <origin xyz="0 0 -0.02" rpy="0 0 0"/>
  </joint>
  <!-- F/T measuring frame on the foot side (wrench the foot/sole receives from the ground, minus the sole plate); see README. -->
  <link name="r_ft_sensor">
  </link>
  <joint name="r_sole_joint" type="fixed">
    <parent link="r_foot"/>
    <child link="r_sole"/>
    <origin xyz="0 0 -0.055" rpy="0 0 0"/>
  </joint>
  <!-- Sole centre, z = 0 on the ground contact plane. -->
  <link name="r_sole">
  </link>
</robot>
