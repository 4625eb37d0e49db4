<?xml version="1.0"?>
<!-- A small point-foot biped, written for this workspace (issue 16): 2.0 kg, legs of 0.30 m (hip to foot),
     three actuated joints per leg (hip roll, hip pitch, knee) and NO ankle: the foot is a 1 cm sphere at the
     shank's end. About the paper's robot scaled by 0.375 in length and 0.068 in mass; torques by m·g·l (5 N·m).
     Inertias are those of the solid shapes named in each <visual>, of uniform density (the shank's includes
     its end sphere). Frames: x forward, y left, z up; the torso frame sits at the middle of the hip line.
     Description: robots/small.toml; docs/robot.md. -->
<robot name="small">
  <link name="torso">
    <inertial>
      <origin xyz="0 0 0.1" rpy="0 0 0"/>
      <mass value="1"/>
      <inertia ixx="0.00453333" ixy="0" ixz="0" iyy="0.00386667" iyz="0" izz="0.00173333"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.1" rpy="0 0 0"/>
      <geometry><box size="0.08 0.12 0.2"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.1" rpy="0 0 0"/>
      <geometry><box size="0.08 0.12 0.2"/></geometry>
    </collision>
  </link>

  <!-- left leg -->
  <joint name="left_hip_roll" type="revolute">
    <parent link="torso"/>
    <child link="left_hip"/>
    <origin xyz="0 0.04 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.6" upper="0.6" effort="5" velocity="25"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="left_hip">
    <inertial>
      <origin xyz="0 0 -0.01" rpy="0 0 0"/>
      <mass value="0.15"/>
      <inertia ixx="3.125e-05" ixy="0" ixz="0" iyy="4e-05" iyz="0" izz="3.125e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.01" rpy="0 0 0"/>
      <geometry><box size="0.04 0.03 0.04"/></geometry>
    </visual>
  </link>
  <joint name="left_hip_pitch" type="revolute">
    <parent link="left_hip"/>
    <child link="left_thigh"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.8" upper="1.0" effort="5" velocity="25"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="left_thigh">
    <inertial>
      <origin xyz="0 0 -0.075" rpy="0 0 0"/>
      <mass value="0.25"/>
      <inertia ixx="0.000486812" ixy="0" ixz="0" iyy="0.000486812" iyz="0" izz="3.6125e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.075" rpy="0 0 0"/>
      <geometry><cylinder radius="0.017" length="0.15"/></geometry>
    </visual>
  </link>
  <joint name="left_knee" type="revolute">
    <parent link="left_thigh"/>
    <child link="left_shank"/>
    <origin xyz="0 0 -0.15" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.1" upper="2.4" effort="5" velocity="25"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="left_shank">
    <inertial>
      <origin xyz="0 0 -0.09" rpy="0 0 0"/>
      <mass value="0.1"/>
      <inertia ixx="0.00024368" ixy="0" ixz="0" iyy="0.00024368" iyz="0" izz="6.56e-06"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.075" rpy="0 0 0"/>
      <geometry><cylinder radius="0.012" length="0.15"/></geometry>
    </visual>
    <visual>
      <origin xyz="0 0 -0.15" rpy="0 0 0"/>
      <geometry><sphere radius="0.01"/></geometry>
    </visual>
    <!-- The foot: one 1 cm sphere at the shank's end, centred on the controlled contact point. Its yaw
         friction is the scenario's rubber pad ([ground] torsional_friction_m). Until 2026-12-23 it was two
         spheres 2 cm apart across the shank, for yaw friction; the stance foot then rocked onto one of
         them, moving the pivot ±1 cm off the contact point the controller models (docs/robot.md, "The small
         robot's push recovery"). -->
    <collision>
      <origin xyz="0 0 -0.15" rpy="0 0 0"/>
      <geometry><sphere radius="0.01"/></geometry>
    </collision>
  </link>

  <!-- right leg -->
  <joint name="right_hip_roll" type="revolute">
    <parent link="torso"/>
    <child link="right_hip"/>
    <origin xyz="0 -0.04 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.6" upper="0.6" effort="5" velocity="25"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="right_hip">
    <inertial>
      <origin xyz="0 0 -0.01" rpy="0 0 0"/>
      <mass value="0.15"/>
      <inertia ixx="3.125e-05" ixy="0" ixz="0" iyy="4e-05" iyz="0" izz="3.125e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.01" rpy="0 0 0"/>
      <geometry><box size="0.04 0.03 0.04"/></geometry>
    </visual>
  </link>
  <joint name="right_hip_pitch" type="revolute">
    <parent link="right_hip"/>
    <child link="right_thigh"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.8" upper="1.0" effort="5" velocity="25"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="right_thigh">
    <inertial>
      <origin xyz="0 0 -0.075" rpy="0 0 0"/>
      <mass value="0.25"/>
      <inertia ixx="0.000486812" ixy="0" ixz="0" iyy="0.000486812" iyz="0" izz="3.6125e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.075" rpy="0 0 0"/>
      <geometry><cylinder radius="0.017" length="0.15"/></geometry>
    </visual>
  </link>
  <joint name="right_knee" type="revolute">
    <parent link="right_thigh"/>
    <child link="right_shank"/>
    <origin xyz="0 0 -0.15" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.1" upper="2.4" effort="5" velocity="25"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="right_shank">
    <inertial>
      <origin xyz="0 0 -0.09" rpy="0 0 0"/>
      <mass value="0.1"/>
      <inertia ixx="0.00024368" ixy="0" ixz="0" iyy="0.00024368" iyz="0" izz="6.56e-06"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.075" rpy="0 0 0"/>
      <geometry><cylinder radius="0.012" length="0.15"/></geometry>
    </visual>
    <visual>
      <origin xyz="0 0 -0.15" rpy="0 0 0"/>
      <geometry><sphere radius="0.01"/></geometry>
    </visual>
    <!-- The foot: one 1 cm sphere at the shank's end, centred on the controlled contact point. Its yaw
         friction is the scenario's rubber pad ([ground] torsional_friction_m). Until 2026-12-23 it was two
         spheres 2 cm apart across the shank, for yaw friction; the stance foot then rocked onto one of
         them, moving the pivot ±1 cm off the contact point the controller models (docs/robot.md, "The small
         robot's push recovery"). -->
    <collision>
      <origin xyz="0 0 -0.15" rpy="0 0 0"/>
      <geometry><sphere radius="0.01"/></geometry>
    </collision>
  </link>
</robot>
