<?xml version="1.0"?>
<!-- mbc biped: 52 kg, trunk with welded head and arms, two 6-DoF legs.
     Joint order (model order) is the order of the revolute joints below.
     Frames: every link frame is its parent joint frame; z up, x forward in the
     zero configuration. l_sole/r_sole: the sole frames (centre of the sole
     rectangle, z along the sole normal); l_foot/r_foot: the ankle frames. -->
<robot name="mbc_biped">
  <link name="torso">
    <inertial>
      <origin xyz="0 0 0.2" rpy="0 0 0"/>
      <mass value="24"/>
      <inertia ixx="0.7048" ixy="0" ixz="0" iyy="0.5968" iyz="0" izz="0.3016"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0.2" rpy="0 0 0"/>
      <geometry><box size="0.22 0.32 0.5"/></geometry>
    </collision>
  </link>
  <link name="head">
    <inertial>
      <origin xyz="0 0 0.11" rpy="0 0 0"/>
      <mass value="4"/>
      <inertia ixx="0.0269333" ixy="0" ixz="0" iyy="0.0269333" iyz="0" izz="0.0216"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0.11" rpy="0 0 0"/>
      <geometry><box size="0.18 0.18 0.22"/></geometry>
    </collision>
  </link>
  <joint name="neck" type="fixed"><parent link="torso"/><child link="head"/><origin xyz="0 0 0.46" rpy="0 0 0"/></joint>
  <link name="l_arm">
    <inertial>
      <origin xyz="0 0 -0.25" rpy="0 0 0"/>
      <mass value="3"/>
      <inertia ixx="0.076825" ixy="0" ixz="0" iyy="0.076825" iyz="0" izz="0.0024"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.25" rpy="0 0 0"/>
      <geometry><cylinder radius="0.04" length="0.55"/></geometry>
    </collision>
  </link>
  <joint name="l_shoulder" type="fixed"><parent link="torso"/><child link="l_arm"/><origin xyz="0 0.2 0.40" rpy="0 0 0"/></joint>
  <link name="r_arm">
    <inertial>
      <origin xyz="0 0 -0.25" rpy="0 0 0"/>
      <mass value="3"/>
      <inertia ixx="0.076825" ixy="0" ixz="0" iyy="0.076825" iyz="0" izz="0.0024"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.25" rpy="0 0 0"/>
      <geometry><cylinder radius="0.04" length="0.55"/></geometry>
    </collision>
  </link>
  <joint name="r_shoulder" type="fixed"><parent link="torso"/><child link="r_arm"/><origin xyz="0 -0.2 0.40" rpy="0 0 0"/></joint>
  <link name="l_hip_yaw_link">
    <inertial>
      <origin xyz="0 0 -0.03" rpy="0 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="0.000416667" ixy="0" ixz="0" iyy="0.000416667" iyz="0" izz="0.000533333"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.03" rpy="0 0 0"/>
      <geometry><box size="0.08 0.08 0.06"/></geometry>
    </collision>
  </link>
  <joint name="l_hip_yaw" type="revolute">
    <parent link="torso"/><child link="l_hip_yaw_link"/>
    <origin xyz="0 0.09 -0.05" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.8" upper="0.8" effort="80" velocity="10"/>
    <dynamics damping="0.05" friction="0"/>
  </joint>
  <link name="l_hip_roll_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="0.000533333" ixy="0" ixz="0" iyy="0.000533333" iyz="0" izz="0.000533333"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.08 0.08 0.08"/></geometry>
    </collision>
  </link>
  <joint name="l_hip_roll" type="revolute">
    <parent link="l_hip_yaw_link"/><child link="l_hip_roll_link"/>
    <origin xyz="0 0 -0.05" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.5" upper="0.5" effort="150" velocity="10"/>
    <dynamics damping="0.05" friction="0"/>
  </joint>
  <link name="l_thigh">
    <inertial>
      <origin xyz="0 0 -0.17" rpy="0 0 0"/>
      <mass value="4"/>
      <inertia ixx="0.0517333" ixy="0" ixz="0" iyy="0.0517333" iyz="0" izz="0.0072"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.19" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.3"/></geometry>
    </collision>
  </link>
  <joint name="l_hip_pitch" type="revolute">
    <parent link="l_hip_roll_link"/><child link="l_thigh"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.8" upper="0.8" effort="150" velocity="10"/>
    <dynamics damping="0.05" friction="0"/>
  </joint>
  <link name="l_shank">
    <inertial>
      <origin xyz="0 0 -0.16" rpy="0 0 0"/>
      <mass value="2.5"/>
      <inertia ixx="0.031349" ixy="0" ixz="0" iyy="0.031349" iyz="0" izz="0.00253125"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.19" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.3"/></geometry>
    </collision>
  </link>
  <joint name="l_knee" type="revolute">
    <parent link="l_thigh"/><child link="l_shank"/>
    <origin xyz="0 0 -0.38" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="2.4" effort="200" velocity="10"/>
    <dynamics damping="0.05" friction="0"/>
  </joint>
  <link name="l_ankle_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="0.0003" ixy="0" ixz="0" iyy="0.0003" iyz="0" izz="0.0003"/>
    </inertial>
  </link>
  <joint name="l_ankle_pitch" type="revolute">
    <parent link="l_shank"/><child link="l_ankle_link"/>
    <origin xyz="0 0 -0.38" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1" upper="1" effort="120" velocity="10"/>
    <dynamics damping="0.05" friction="0"/>
  </joint>
  <link name="l_foot">
    <inertial>
      <origin xyz="0.02 0 -0.055" rpy="0 0 0"/>
      <mass value="1"/>
      <inertia ixx="0.00140833" ixy="0" ixz="0" iyy="0.00424167" iyz="0" izz="0.00523333"/>
    </inertial>
  </link>
  <joint name="l_ankle_roll" type="revolute">
    <parent link="l_ankle_link"/><child link="l_foot"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.6" upper="0.6" effort="80" velocity="10"/>
    <dynamics damping="0.05" friction="0"/>
  </joint>
  <!-- sole frame: centre of the sole rectangle; its collision box is the sole block -->
  <link name="l_sole">
    <collision>
      <origin xyz="0 0 0.025" rpy="0 0 0"/>
      <geometry><box size="0.22 0.12 0.05"/></geometry>
    </collision>
  </link>
  <joint name="l_sole_joint" type="fixed"><parent link="l_foot"/><child link="l_sole"/><origin xyz="0.02 0 -0.08" rpy="0 0 0"/></joint>
  <link name="r_hip_yaw_link">
    <inertial>
      <origin xyz="0 0 -0.03" rpy="0 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="0.000416667" ixy="0" ixz="0" iyy="0.000416667" iyz="0" izz="0.000533333"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.03" rpy="0 0 0"/>
      <geometry><box size="0.08 0.08 0.06"/></geometry>
    </collision>
  </link>
  <joint name="r_hip_yaw" type="revolute">
    <parent link="torso"/><child link="r_hip_yaw_link"/>
    <origin xyz="0 -0.09 -0.05" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.8" upper="0.8" effort="80" velocity="10"/>
    <dynamics damping="0.05" friction="0"/>
  </joint>
  <link name="r_hip_roll_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="0.000533333" ixy="0" ixz="0" iyy="0.000533333" iyz="0" izz="0.000533333"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.08 0.08 0.08"/></geometry>
    </collision>
  </link>
  <joint name="r_hip_roll" type="revolute">
    <parent link="r_hip_yaw_link"/><child link="r_hip_roll_link"/>
    <origin xyz="0 0 -0.05" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.5" upper="0.5" effort="150" velocity="10"/>
    <dynamics damping="0.05" friction="0"/>
  </joint>
  <link name="r_thigh">
    <inertial>
      <origin xyz="0 0 -0.17" rpy="0 0 0"/>
      <mass value="4"/>
      <inertia ixx="0.0517333" ixy="0" ixz="0" iyy="0.0517333" iyz="0" izz="0.0072"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.19" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.3"/></geometry>
    </collision>
  </link>
  <joint name="r_hip_pitch" type="revolute">
    <parent link="r_hip_roll_link"/><child link="r_thigh"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.8" upper="0.8" effort="150" velocity="10"/>
    <dynamics damping="0.05" friction="0"/>
  </joint>
  <link name="r_shank">
    <inertial>
      <origin xyz="0 0 -0.16" rpy="0 0 0"/>
      <mass value="2.5"/>
      <inertia ixx="0.031349" ixy="0" ixz="0" iyy="0.031349" iyz="0" izz="0.00253125"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.19" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.3"/></geometry>
    </collision>
  </link>
  <joint name="r_knee" type="revolute">
    <parent link="r_thigh"/><child link="r_shank"/>
    <origin xyz="0 0 -0.38" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="2.4" effort="200" velocity="10"/>
    <dynamics damping="0.05" friction="0"/>
  </joint>
  <link name="r_ankle_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="0.0003" ixy="0" ixz="0" iyy="0.0003" iyz="0" izz="0.0003"/>
    </inertial>
  </link>
  <joint name="r_ankle_pitch" type="revolute">
    <parent link="r_shank"/><child link="r_ankle_link"/>
    <origin xyz="0 0 -0.38" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1" upper="1" effort="120" velocity="10"/>
    <dynamics damping="0.05" friction="0"/>
  </joint>
  <link name="r_foot">
    <inertial>
      <origin xyz="0.02 0 -0.055" rpy="0 0 0"/>
      <mass value="1"/>
      <inertia ixx="0.00140833" ixy="0" ixz="0" iyy="0.00424167" iyz="0" izz="0.00523333"/>
    </inertial>
  </link>
  <joint name="r_ankle_roll" type="revolute">
    <parent link="r_ankle_link"/><child link="r_foot"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.6" upper="0.6" effort="80" velocity="10"/>
    <dynamics damping="0.05" friction="0"/>
  </joint>
  <!-- sole frame: centre of the sole rectangle; its collision box is the sole block -->
  <link name="r_sole">
    <collision>
      <origin xyz="0 0 0.025" rpy="0 0 0"/>
      <geometry><box size="0.22 0.12 0.05"/></geometry>
    </collision>
  </link>
  <joint name="r_sole_joint" type="fixed"><parent link="r_foot"/><child link="r_sole"/><origin xyz="0.02 0 -0.08" rpy="0 0 0"/></joint>
</robot>
