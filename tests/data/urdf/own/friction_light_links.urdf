<?xml version="1.0"?>
<!-- friction_light_links: a test robot written for this project (tools/make_test_robots.py). -->
<robot name="friction_light_links">
  <link name="base"/>
  <link name="shoulder_yaw_link"><inertial><origin xyz="0 0 0"/><mass value="0.0"/><inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial></link>
  <joint name="shoulder_yaw" type="revolute"><parent link="base"/><child link="shoulder_yaw_link"/><origin xyz="0 0 0.3" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-2.0" upper="2.0" effort="100" velocity="2"/><dynamics damping="1.0" friction="1.0"/></joint>
  <link name="shoulder_roll_link"><inertial><origin xyz="0 0 0"/><mass value="0.0"/><inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial></link>
  <joint name="shoulder_roll" type="revolute"><parent link="shoulder_yaw_link"/><child link="shoulder_roll_link"/><origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="1 0 0"/><limit lower="-1.5" upper="1.5" effort="100" velocity="2"/><dynamics damping="1.0" friction="1.0"/></joint>
  <link name="upper_arm"><inertial><origin xyz="0 0 0.15"/><mass value="2.0"/><inertia ixx="0.0156" ixy="0" ixz="0" iyy="0.0156" iyz="0" izz="0.0012"/></inertial></link>
  <joint name="shoulder_pitch" type="revolute"><parent link="shoulder_roll_link"/><child link="upper_arm"/><origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-1.5" upper="1.5" effort="100" velocity="2"/><dynamics damping="1.0" friction="1.0"/></joint>
  <link name="forearm"><inertial><origin xyz="0 0 0.12"/><mass value="1.0"/><inertia ixx="0.00500833" ixy="0" ixz="0" iyy="0.00500833" iyz="0" izz="0.000416667"/></inertial></link>
  <joint name="elbow" type="revolute"><parent link="upper_arm"/><child link="forearm"/><origin xyz="0 0 0.3" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-2.0" upper="0.2" effort="100" velocity="2"/><dynamics damping="1.0" friction="1.0"/></joint>
  <link name="wrist_link"><inertial><origin xyz="0 0 0.02"/><mass value="0.1"/><inertia ixx="2.08333e-05" ixy="0" ixz="0" iyy="2.08333e-05" iyz="0" izz="1.5e-05"/></inertial></link>
  <joint name="wrist" type="revolute"><parent link="forearm"/><child link="wrist_link"/><origin xyz="0 0 0.24" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-2.0" upper="2.0" effort="100" velocity="2"/><dynamics damping="1.0" friction="1.0"/></joint>
  <link name="flange"><inertial><origin xyz="0 0 0.01"/><mass value="0.05"/><inertia ixx="5.41667e-06" ixy="0" ixz="0" iyy="5.41667e-06" iyz="0" izz="7.5e-06"/></inertial></link>
  <joint name="wrist_flex" type="revolute"><parent link="wrist_link"/><child link="flange"/><origin xyz="0 0 0.04" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-1.5" upper="1.5" effort="100" velocity="2"/><dynamics damping="1.0" friction="1.0"/></joint>
  <link name="hand_finger1_1"><inertial><origin xyz="0 0 0.02"/><mass value="0.03"/><inertia ixx="4.36e-06" ixy="0" ixz="0" iyy="4.36e-06" iyz="0" izz="7.2e-07"/></inertial></link>
  <joint name="hand_finger1_joint1" type="revolute"><parent link="flange"/><child link="hand_finger1_1"/><origin xyz="-0.01 0.0 0.04" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="0.0" upper="1.4" effort="100" velocity="2"/><dynamics damping="1.0" friction="1.0"/></joint>
  <link name="hand_finger2_1"><inertial><origin xyz="0 0 0.02"/><mass value="0.03"/><inertia ixx="4.36e-06" ixy="0" ixz="0" iyy="4.36e-06" iyz="0" izz="7.2e-07"/></inertial></link>
  <joint name="hand_finger2_joint1" type="revolute"><parent link="flange"/><child link="hand_finger2_1"/><origin xyz="0.01 0.0 0.04" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="0.0" upper="1.4" effort="100" velocity="2"/><dynamics damping="1.0" friction="1.0"/></joint>
  <link name="sensor_mount"><inertial><origin xyz="0 0 0"/><mass value="0.0"/><inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial></link>
  <joint name="sensor_pan" type="revolute"><parent link="flange"/><child link="sensor_mount"/><origin xyz="0 0.02 0.01" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-1.0" upper="1.0" effort="100" velocity="2"/><dynamics damping="0.1" friction="0.05"/></joint>
</robot>
