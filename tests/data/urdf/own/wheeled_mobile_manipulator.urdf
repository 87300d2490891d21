<?xml version="1.0"?>
<!-- wheeled_mobile_manipulator: a test robot written for this project (tools/make_test_robots.py). -->
<robot name="wheeled_mobile_manipulator">
  <link name="base_footprint"/>
  <link name="base_link"><inertial><origin xyz="0 0 0.15"/><mass value="30.0"/><inertia ixx="0.85" ixy="0" ixz="0" iyy="1.125" iyz="0" izz="1.525"/></inertial></link>
  <joint name="base_joint" type="fixed"><parent link="base_footprint"/><child link="base_link"/><origin xyz="0 0 0" rpy="0 0 0"/></joint>
  <link name="left_wheel"><inertial><origin xyz="0 0 0"/><mass value="1.2"/><inertia ixx="0.00316" ixy="0" ixz="0" iyy="0.00316" iyz="0" izz="0.006"/></inertial></link>
  <joint name="left_wheel_joint" type="continuous"><parent link="base_link"/><child link="left_wheel"/><origin xyz="0 0.25 0.1" rpy="-1.5708 0 0"/><axis xyz="0 0 1"/></joint>
  <link name="right_wheel"><inertial><origin xyz="0 0 0"/><mass value="1.2"/><inertia ixx="0.00316" ixy="0" ixz="0" iyy="0.00316" iyz="0" izz="0.006"/></inertial></link>
  <joint name="right_wheel_joint" type="continuous"><parent link="base_link"/><child link="right_wheel"/><origin xyz="0 -0.25 0.1" rpy="-1.5708 0 0"/><axis xyz="0 0 1"/></joint>
  <link name="caster_front_swivel"><inertial><origin xyz="0.0 0 -0.02"/><mass value="0.1"/><inertia ixx="2.08333e-05" ixy="0" ixz="0" iyy="2.08333e-05" iyz="0" izz="1.5e-05"/></inertial></link>
  <joint name="caster_front_swivel_joint" type="continuous"><parent link="base_link"/><child link="caster_front_swivel"/><origin xyz="0.25 0 0.06" rpy="0 0 0"/><axis xyz="0 0 1"/></joint>
  <link name="caster_front_wheel"><inertial><origin xyz="0 0 0"/><mass value="0.08"/><inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="1e-05"/></inertial></link>
  <joint name="caster_front_wheel_joint" type="continuous"><parent link="caster_front_swivel"/><child link="caster_front_wheel"/><origin xyz="-0.02 0 -0.04" rpy="-1.5708 0 0"/><axis xyz="0 0 1"/></joint>
  <link name="caster_back_swivel"><inertial><origin xyz="0.0 0 -0.02"/><mass value="0.1"/><inertia ixx="2.08333e-05" ixy="0" ixz="0" iyy="2.08333e-05" iyz="0" izz="1.5e-05"/></inertial></link>
  <joint name="caster_back_swivel_joint" type="continuous"><parent link="base_link"/><child link="caster_back_swivel"/><origin xyz="-0.25 0 0.06" rpy="0 0 0"/><axis xyz="0 0 1"/></joint>
  <link name="caster_back_wheel"><inertial><origin xyz="0 0 0"/><mass value="0.08"/><inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="1e-05"/></inertial></link>
  <joint name="caster_back_wheel_joint" type="continuous"><parent link="caster_back_swivel"/><child link="caster_back_wheel"/><origin xyz="-0.02 0 -0.04" rpy="-1.5708 0 0"/><axis xyz="0 0 1"/></joint>
  <link name="torso"><inertial><origin xyz="0 0 0.2"/><mass value="8.0"/><inertia ixx="0.148333" ixy="0" ixz="0" iyy="0.148333" iyz="0" izz="0.0833333"/></inertial></link>
  <joint name="torso_lift_joint" type="prismatic"><parent link="base_link"/><child link="torso"/><origin xyz="0 0 0.3" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="0.0" upper="0.35" effort="100" velocity="2"/></joint>
  <link name="head_pan_link"><inertial><origin xyz="0 0 0.03"/><mass value="0.5"/><inertia ixx="0.000566667" ixy="0" ixz="0" iyy="0.000566667" iyz="0" izz="0.000833333"/></inertial></link>
  <joint name="head_pan_joint" type="revolute"><parent link="torso"/><child link="head_pan_link"/><origin xyz="0 0 0.45" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-1.2" upper="1.2" effort="100" velocity="2"/></joint>
  <link name="head_camera"><inertial><origin xyz="0 0 0"/><mass value="0.0"/><inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial></link>
  <joint name="head_tilt_joint" type="revolute"><parent link="head_pan_link"/><child link="head_camera"/><origin xyz="0 0 0.06" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-0.8" upper="0.8" effort="100" velocity="2"/></joint>
  <link name="arm_link1"><inertial><origin xyz="0 0 0.075"/><mass value="3.0"/><inertia ixx="0.007225" ixy="0" ixz="0" iyy="0.007225" iyz="0" izz="0.0032"/></inertial></link>
  <joint name="arm_joint1" type="revolute"><parent link="torso"/><child link="arm_link1"/><origin xyz="0.1 0.0 0.35" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-2.5" upper="2.5" effort="100" velocity="2"/></joint>
  <link name="arm_link2"><inertial><origin xyz="0 0 0.15"/><mass value="2.5"/><inertia ixx="0.0200833" ixy="0" ixz="0" iyy="0.0200833" iyz="0" izz="0.00266667"/></inertial></link>
  <joint name="arm_joint2" type="revolute"><parent link="arm_link1"/><child link="arm_link2"/><origin xyz="0 0 0.15" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-2.5" upper="2.5" effort="100" velocity="2"/></joint>
  <link name="arm_link3"><inertial><origin xyz="0 0 0.05"/><mass value="2.0"/><inertia ixx="0.00273333" ixy="0" ixz="0" iyy="0.00273333" iyz="0" izz="0.00213333"/></inertial></link>
  <joint name="arm_joint3" type="revolute"><parent link="arm_link2"/><child link="arm_link3"/><origin xyz="0 0 0.3" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-2.5" upper="2.5" effort="100" velocity="2"/></joint>
  <link name="arm_link4"><inertial><origin xyz="0 0 0.15"/><mass value="1.5"/><inertia ixx="0.01205" ixy="0" ixz="0" iyy="0.01205" iyz="0" izz="0.0016"/></inertial></link>
  <joint name="arm_joint4" type="revolute"><parent link="arm_link3"/><child link="arm_link4"/><origin xyz="0 0 0.1" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-2.5" upper="2.5" effort="100" velocity="2"/></joint>
  <link name="arm_link5"><inertial><origin xyz="0 0 0.05"/><mass value="1.0"/><inertia ixx="0.00136667" ixy="0" ixz="0" iyy="0.00136667" iyz="0" izz="0.00106667"/></inertial></link>
  <joint name="arm_joint5" type="revolute"><parent link="arm_link4"/><child link="arm_link5"/><origin xyz="0 0 0.3" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-2.5" upper="2.5" effort="100" velocity="2"/></joint>
  <link name="arm_link6"><inertial><origin xyz="0 0 0.05"/><mass value="0.7"/><inertia ixx="0.000956667" ixy="0" ixz="0" iyy="0.000956667" iyz="0" izz="0.000746667"/></inertial></link>
  <joint name="arm_joint6" type="revolute"><parent link="arm_link5"/><child link="arm_link6"/><origin xyz="0 0 0.1" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-2.5" upper="2.5" effort="100" velocity="2"/></joint>
  <link name="arm_link7"><inertial><origin xyz="0 0 0.04"/><mass value="0.4"/><inertia ixx="0.000426667" ixy="0" ixz="0" iyy="0.000426667" iyz="0" izz="0.000426667"/></inertial></link>
  <joint name="arm_joint7" type="revolute"><parent link="arm_link6"/><child link="arm_link7"/><origin xyz="0 0 0.1" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-2.5" upper="2.5" effort="100" velocity="2"/></joint>
  <link name="gripper_palm"><inertial><origin xyz="0 0 0.02"/><mass value="0.3"/><inertia ixx="8e-05" ixy="0" ixz="0" iyy="0.0002" iyz="0" izz="0.0002"/></inertial></link>
  <joint name="gripper_fixed" type="fixed"><parent link="arm_link7"/><child link="gripper_palm"/><origin xyz="0 0 0.08" rpy="0 0 0"/></joint>
  <link name="gripper_finger1_1"><inertial><origin xyz="0 0 0.025"/><mass value="0.03"/><inertia ixx="6.61e-06" ixy="0" ixz="0" iyy="6.61e-06" iyz="0" izz="7.2e-07"/></inertial></link>
  <joint name="gripper_finger1_joint1" type="prismatic"><parent link="gripper_palm"/><child link="gripper_finger1_1"/><origin xyz="-0.01 0.0 0.04" rpy="0 0 0"/><axis xyz="1 0 0"/><limit lower="0.0" upper="0.04" effort="100" velocity="2"/></joint>
  <link name="gripper_finger2_1"><inertial><origin xyz="0 0 0.025"/><mass value="0.03"/><inertia ixx="6.61e-06" ixy="0" ixz="0" iyy="6.61e-06" iyz="0" izz="7.2e-07"/></inertial></link>
  <joint name="gripper_finger2_joint1" type="prismatic"><parent link="gripper_palm"/><child link="gripper_finger2_1"/><origin xyz="0.01 0.0 0.04" rpy="0 0 0"/><axis xyz="-1 0 0"/><limit lower="0.0" upper="0.04" effort="100" velocity="2"/></joint>
  <link name="gripper_tool_frame"/>
  <joint name="gripper_tool_joint" type="fixed"><parent link="gripper_palm"/><child link="gripper_tool_frame"/><origin xyz="0 0 0.1" rpy="0 0 0"/></joint>
</robot>
