<?xml version="1.0"?>
<!-- The hip-yaw variant of the paper's point-foot biped (robots/biped.urdf; docs/robot.md, "The hip-yaw variant"):
     a hip-yaw joint (axis z, effort 50 N·m, ±0.6 rad) at the top of each leg, between the torso and the hip roll,
     on the same point as the hip roll and pitch axes, carrying a light yaw link of 0.3 kg taken from the hip
     link (2.3 → 2.0 kg), so the mass stays 29.3 kg and the leg's CoM barely moves.
     torso 15.1 kg; per leg yaw link 0.3 kg, hip 2.0 kg, thigh 3.5 kg, shank 1.1 kg, foot 0.2 kg (29.3 kg in all).
     Eight actuated revolute joints (hip yaw, hip roll, hip pitch, knee pitch per leg) and one PASSIVE ankle pitch per leg:
     the ankles have effort="0" and no actuator; the small foot under each ankle only gives the contact a little
     yaw friction. Inertias are those of the solid shapes named in each <visual>, of uniform density.
     Frames: x forward, y left, z up; the torso frame sits at the middle of the hip line.
     Dimensions and derived numbers: docs/robot.md. -->
<robot name="biped_yaw">
  <link name="torso">
    <inertial>
      <origin xyz="0 0 0.25" rpy="0 0 0"/>
      <mass value="15.1"/>
      <inertia ixx="0.427833" ixy="0" ixz="0" iyy="0.355353" iyz="0" izz="0.15402"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.25" rpy="0 0 0"/>
      <geometry><box size="0.18 0.30 0.50"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.25" rpy="0 0 0"/>
      <geometry><box size="0.18 0.30 0.50"/></geometry>
    </collision>
  </link>

  <!-- left leg -->
  <joint name="left_hip_yaw" type="revolute">
    <parent link="torso"/>
    <child link="left_yaw_link"/>
    <origin xyz="0 0.1 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.6" upper="0.6" effort="50" velocity="15"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <!-- Yaw link: a 0.3 kg cylinder, radius 4 cm, 4 cm tall, centred on the hip point. -->
  <link name="left_yaw_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.3"/>
      <inertia ixx="0.00016" ixy="0" ixz="0" iyy="0.00016" iyz="0" izz="0.00024"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.04" length="0.04"/></geometry>
    </visual>
  </link>
  <joint name="left_hip_roll" type="revolute">
    <parent link="left_yaw_link"/>
    <child link="left_hip"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.6" upper="0.6" effort="150" velocity="15"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="left_hip">
    <inertial>
      <origin xyz="0 0 -0.03" rpy="0 0 0"/>
      <mass value="2.0"/>
      <inertia ixx="0.00273333" ixy="0" ixz="0" iyy="0.00333333" iyz="0" izz="0.00273333"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.03" rpy="0 0 0"/>
      <geometry><box size="0.10 0.08 0.10"/></geometry>
    </visual>
  </link>
  <joint name="left_hip_pitch" type="revolute">
    <parent link="left_hip"/>
    <child link="left_thigh"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.8" upper="1.0" effort="150" velocity="15"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="left_thigh">
    <inertial>
      <origin xyz="0 0 -0.2" rpy="0 0 0"/>
      <mass value="3.5"/>
      <inertia ixx="0.0484385" ixy="0" ixz="0" iyy="0.0484385" iyz="0" izz="0.00354375"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.2" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.4"/></geometry>
    </visual>
  </link>
  <joint name="left_knee" type="revolute">
    <parent link="left_thigh"/>
    <child link="left_shank"/>
    <origin xyz="0 0 -0.4" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.1" upper="2.4" effort="150" velocity="15"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="left_shank">
    <inertial>
      <origin xyz="0 0 -0.2" rpy="0 0 0"/>
      <mass value="1.1"/>
      <inertia ixx="0.0149142" ixy="0" ixz="0" iyy="0.0149142" iyz="0" izz="0.000495"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.2" rpy="0 0 0"/>
      <geometry><cylinder radius="0.03" length="0.4"/></geometry>
    </visual>
  </link>
  <!-- Passive ankle: no actuator (effort 0). -->
  <joint name="left_ankle" type="revolute">
    <parent link="left_shank"/>
    <child link="left_foot"/>
    <origin xyz="0 0 -0.4" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.5" upper="1.5" effort="0" velocity="30"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="left_foot">
    <inertial>
      <origin xyz="0 0 -0.005" rpy="0 0 0"/>
      <mass value="0.2"/>
      <inertia ixx="8.33333e-06" ixy="0" ixz="0" iyy="6.16667e-05" iyz="0" izz="6.66667e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.005" rpy="0 0 0"/>
      <geometry><box size="0.06 0.02 0.01"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 -0.005" rpy="0 0 0"/>
      <geometry><box size="0.06 0.02 0.01"/></geometry>
    </collision>
  </link>

  <!-- right leg -->
  <joint name="right_hip_yaw" type="revolute">
    <parent link="torso"/>
    <child link="right_yaw_link"/>
    <origin xyz="0 -0.1 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.6" upper="0.6" effort="50" velocity="15"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <!-- Yaw link: a 0.3 kg cylinder, radius 4 cm, 4 cm tall, centred on the hip point. -->
  <link name="right_yaw_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.3"/>
      <inertia ixx="0.00016" ixy="0" ixz="0" iyy="0.00016" iyz="0" izz="0.00024"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.04" length="0.04"/></geometry>
    </visual>
  </link>
  <joint name="right_hip_roll" type="revolute">
    <parent link="right_yaw_link"/>
    <child link="right_hip"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.6" upper="0.6" effort="150" velocity="15"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="right_hip">
    <inertial>
      <origin xyz="0 0 -0.03" rpy="0 0 0"/>
      <mass value="2.0"/>
      <inertia ixx="0.00273333" ixy="0" ixz="0" iyy="0.00333333" iyz="0" izz="0.00273333"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.03" rpy="0 0 0"/>
      <geometry><box size="0.10 0.08 0.10"/></geometry>
    </visual>
  </link>
  <joint name="right_hip_pitch" type="revolute">
    <parent link="right_hip"/>
    <child link="right_thigh"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.8" upper="1.0" effort="150" velocity="15"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="right_thigh">
    <inertial>
      <origin xyz="0 0 -0.2" rpy="0 0 0"/>
      <mass value="3.5"/>
      <inertia ixx="0.0484385" ixy="0" ixz="0" iyy="0.0484385" iyz="0" izz="0.00354375"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.2" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.4"/></geometry>
    </visual>
  </link>
  <joint name="right_knee" type="revolute">
    <parent link="right_thigh"/>
    <child link="right_shank"/>
    <origin xyz="0 0 -0.4" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.1" upper="2.4" effort="150" velocity="15"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="right_shank">
    <inertial>
      <origin xyz="0 0 -0.2" rpy="0 0 0"/>
      <mass value="1.1"/>
      <inertia ixx="0.0149142" ixy="0" ixz="0" iyy="0.0149142" iyz="0" izz="0.000495"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.2" rpy="0 0 0"/>
      <geometry><cylinder radius="0.03" length="0.4"/></geometry>
    </visual>
  </link>
  <!-- Passive ankle: no actuator (effort 0). -->
  <joint name="right_ankle" type="revolute">
    <parent link="right_shank"/>
    <child link="right_foot"/>
    <origin xyz="0 0 -0.4" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.5" upper="1.5" effort="0" velocity="30"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="right_foot">
    <inertial>
      <origin xyz="0 0 -0.005" rpy="0 0 0"/>
      <mass value="0.2"/>
      <inertia ixx="8.33333e-06" ixy="0" ixz="0" iyy="6.16667e-05" iyz="0" izz="6.66667e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.005" rpy="0 0 0"/>
      <geometry><box size="0.06 0.02 0.01"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 -0.005" rpy="0 0 0"/>
      <geometry><box size="0.06 0.02 0.01"/></geometry>
    </collision>
  </link>
</robot>
