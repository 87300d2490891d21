<?xml version="1.0"?>
<!--
  Planar dual-arm three-link robot of the VDC paper (Table 1), fixed base.
  All motion is in the base x-y plane: every arm joint turns about z.
  Per link: m = 10 kg, L = 0.5 m, I_o = 1 kg m^2 about z through the mass centre,
  mass centre at d = L/2 on the link x axis (which points along the link).
  Joint Coulomb friction k_c = 0.4 N m is given as <dynamics friction>; the joint rotor
  inertia I_m = 2 kg m^2 has no URDF element and belongs in the scenario file.
  See README.md beside this file for every value the paper leaves open.
-->
<robot name="dual_arm_3link">

  <!-- base: 100 kg box 0.4 x 0.5 x 0.2 m, mass centre at its frame origin, welded to the world -->
  <link name="base">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="100"/>
      <inertia ixx="2.41667" ixy="0" ixz="0" iyy="1.66667" iyz="0" izz="3.41667"/>
    </inertial>
  </link>

  <!-- ===== left arm: root at y = +0.25 m on the base, pointing along base +x at q = 0 ===== -->
  <joint name="left_joint1" type="revolute">
    <parent link="base"/>
    <child link="left_link1"/>
    <origin xyz="0 0.25 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.2" upper="3.2" effort="1000" velocity="10"/>
    <dynamics damping="0" friction="0.4"/>
  </joint>
  <link name="left_link1">
    <inertial>
      <origin xyz="0.25 0 0" rpy="0 0 0"/>
      <mass value="10"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/>
    </inertial>
  </link>
  <joint name="left_joint2" type="revolute">
    <parent link="left_link1"/>
    <child link="left_link2"/>
    <origin xyz="0.5 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.2" upper="3.2" effort="1000" velocity="10"/>
    <dynamics damping="0" friction="0.4"/>
  </joint>
  <link name="left_link2">
    <inertial>
      <origin xyz="0.25 0 0" rpy="0 0 0"/>
      <mass value="10"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/>
    </inertial>
  </link>
  <joint name="left_joint3" type="revolute">
    <parent link="left_link2"/>
    <child link="left_link3"/>
    <origin xyz="0.5 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.2" upper="3.2" effort="1000" velocity="10"/>
    <dynamics damping="0" friction="0.4"/>
  </joint>
  <link name="left_link3">
    <inertial>
      <origin xyz="0.25 0 0" rpy="0 0 0"/>
      <mass value="10"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/>
    </inertial>
  </link>
  <!-- end-effector frame {o} of the paper: tip of link 3, x along the last link -->
  <joint name="left_tool_joint" type="fixed">
    <parent link="left_link3"/>
    <child link="left_tool"/>
    <origin xyz="0.5 0 0" rpy="0 0 0"/>
  </joint>
  <link name="left_tool"/>

  <!-- ===== right arm: root at y = -0.25 m on the base, pointing along base +x at q = 0 ===== -->
  <joint name="right_joint1" type="revolute">
    <parent link="base"/>
    <child link="right_link1"/>
    <origin xyz="0 -0.25 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.2" upper="3.2" effort="1000" velocity="10"/>
    <dynamics damping="0" friction="0.4"/>
  </joint>
  <link name="right_link1">
    <inertial>
      <origin xyz="0.25 0 0" rpy="0 0 0"/>
      <mass value="10"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/>
    </inertial>
  </link>
  <joint name="right_joint2" type="revolute">
    <parent link="right_link1"/>
    <child link="right_link2"/>
    <origin xyz="0.5 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.2" upper="3.2" effort="1000" velocity="10"/>
    <dynamics damping="0" friction="0.4"/>
  </joint>
  <link name="right_link2">
    <inertial>
      <origin xyz="0.25 0 0" rpy="0 0 0"/>
      <mass value="10"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/>
    </inertial>
  </link>
  <joint name="right_joint3" type="revolute">
    <parent link="right_link2"/>
    <child link="right_link3"/>
    <origin xyz="0.5 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.2" upper="3.2" effort="1000" velocity="10"/>
    <dynamics damping="0" friction="0.4"/>
  </joint>
  <link name="right_link3">
    <inertial>
      <origin xyz="0.25 0 0" rpy="0 0 0"/>
      <mass value="10"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/>
    </inertial>
  </link>
  <!-- end-effector frame {o} of the paper: tip of link 3, x along the last link -->
  <joint name="right_tool_joint" type="fixed">
    <parent link="right_link3"/>
    <child link="right_tool"/>
    <origin xyz="0.5 0 0" rpy="0 0 0"/>
  </joint>
  <link name="right_tool"/>

</robot>
