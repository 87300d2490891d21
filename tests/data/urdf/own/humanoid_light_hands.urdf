<?xml version="1.0"?>
<!-- humanoid_light_hands: a test robot written for this project (tools/make_test_robots.py). -->
<robot name="humanoid_light_hands">
  <link name="pelvis"><inertial><origin xyz="0 0 0.05"/><mass value="8.0"/><inertia ixx="0.075" ixy="0" ixz="0" iyy="0.0566667" iyz="0" izz="0.101667"/></inertial></link>
  <link name="l_hip_yaw_link"><inertial><origin xyz="0 0 0.025"/><mass value="1.0"/><inertia ixx="0.000741667" ixy="0" ixz="0" iyy="0.000741667" iyz="0" izz="0.00106667"/></inertial></link>
  <joint name="l_hip_yaw" type="revolute"><parent link="pelvis"/><child link="l_hip_yaw_link"/><origin xyz="0 0.1 -0.05" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-1.2" upper="1.2" effort="100" velocity="2"/></joint>
  <link name="l_hip_roll_link"><inertial><origin xyz="0 0 0.025"/><mass value="1.0"/><inertia ixx="0.000741667" ixy="0" ixz="0" iyy="0.000741667" iyz="0" izz="0.00106667"/></inertial></link>
  <joint name="l_hip_roll" type="revolute"><parent link="l_hip_yaw_link"/><child link="l_hip_roll_link"/><origin xyz="0 0 0.05" rpy="0 0 0"/><axis xyz="1 0 0"/><limit lower="-1.2" upper="1.2" effort="100" velocity="2"/></joint>
  <link name="l_hip_pitch_link"><inertial><origin xyz="0 0 -0.2"/><mass value="4.0"/><inertia ixx="0.0554667" ixy="0" ixz="0" iyy="0.0554667" iyz="0" izz="0.00426667"/></inertial></link>
  <joint name="l_hip_pitch" type="revolute"><parent link="l_hip_roll_link"/><child link="l_hip_pitch_link"/><origin xyz="0 0 0.05" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-1.2" upper="1.2" effort="100" velocity="2"/></joint>
  <link name="l_knee_link"><inertial><origin xyz="0 0 -0.2"/><mass value="2.5"/><inertia ixx="0.0346667" ixy="0" ixz="0" iyy="0.0346667" iyz="0" izz="0.00266667"/></inertial></link>
  <joint name="l_knee" type="revolute"><parent link="l_hip_pitch_link"/><child link="l_knee_link"/><origin xyz="0 0 -0.4" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-1.2" upper="1.2" effort="100" velocity="2"/></joint>
  <link name="l_ankle_pitch_link"><inertial><origin xyz="0 0 -0.015"/><mass value="0.5"/><inertia ixx="0.000304167" ixy="0" ixz="0" iyy="0.000304167" iyz="0" izz="0.000533333"/></inertial></link>
  <joint name="l_ankle_pitch" type="revolute"><parent link="l_knee_link"/><child link="l_ankle_pitch_link"/><origin xyz="0 0 -0.4" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-1.2" upper="1.2" effort="100" velocity="2"/></joint>
  <link name="l_ankle_roll_link"><inertial><origin xyz="0 0 -0.025"/><mass value="0.8"/><inertia ixx="0.000593333" ixy="0" ixz="0" iyy="0.000593333" iyz="0" izz="0.000853333"/></inertial></link>
  <joint name="l_ankle_roll" type="revolute"><parent link="l_ankle_pitch_link"/><child link="l_ankle_roll_link"/><origin xyz="0 0 -0.03" rpy="0 0 0"/><axis xyz="1 0 0"/><limit lower="-1.2" upper="1.2" effort="100" velocity="2"/></joint>
  <link name="r_hip_yaw_link"><inertial><origin xyz="0 0 0.025"/><mass value="1.0"/><inertia ixx="0.000741667" ixy="0" ixz="0" iyy="0.000741667" iyz="0" izz="0.00106667"/></inertial></link>
  <joint name="r_hip_yaw" type="revolute"><parent link="pelvis"/><child link="r_hip_yaw_link"/><origin xyz="0 -0.1 -0.05" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-1.2" upper="1.2" effort="100" velocity="2"/></joint>
  <link name="r_hip_roll_link"><inertial><origin xyz="0 0 0.025"/><mass value="1.0"/><inertia ixx="0.000741667" ixy="0" ixz="0" iyy="0.000741667" iyz="0" izz="0.00106667"/></inertial></link>
  <joint name="r_hip_roll" type="revolute"><parent link="r_hip_yaw_link"/><child link="r_hip_roll_link"/><origin xyz="0 0 0.05" rpy="0 0 0"/><axis xyz="1 0 0"/><limit lower="-1.2" upper="1.2" effort="100" velocity="2"/></joint>
  <link name="r_hip_pitch_link"><inertial><origin xyz="0 0 -0.2"/><mass value="4.0"/><inertia ixx="0.0554667" ixy="0" ixz="0" iyy="0.0554667" iyz="0" izz="0.00426667"/></inertial></link>
  <joint name="r_hip_pitch" type="revolute"><parent link="r_hip_roll_link"/><child link="r_hip_pitch_link"/><origin xyz="0 0 0.05" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-1.2" upper="1.2" effort="100" velocity="2"/></joint>
  <link name="r_knee_link"><inertial><origin xyz="0 0 -0.2"/><mass value="2.5"/><inertia ixx="0.0346667" ixy="0" ixz="0" iyy="0.0346667" iyz="0" izz="0.00266667"/></inertial></link>
  <joint name="r_knee" type="revolute"><parent link="r_hip_pitch_link"/><child link="r_knee_link"/><origin xyz="0 0 -0.4" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-1.2" upper="1.2" effort="100" velocity="2"/></joint>
  <link name="r_ankle_pitch_link"><inertial><origin xyz="0 0 -0.015"/><mass value="0.5"/><inertia ixx="0.000304167" ixy="0" ixz="0" iyy="0.000304167" iyz="0" izz="0.000533333"/></inertial></link>
  <joint name="r_ankle_pitch" type="revolute"><parent link="r_knee_link"/><child link="r_ankle_pitch_link"/><origin xyz="0 0 -0.4" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-1.2" upper="1.2" effort="100" velocity="2"/></joint>
  <link name="r_ankle_roll_link"><inertial><origin xyz="0 0 -0.025"/><mass value="0.8"/><inertia ixx="0.000593333" ixy="0" ixz="0" iyy="0.000593333" iyz="0" izz="0.000853333"/></inertial></link>
  <joint name="r_ankle_roll" type="revolute"><parent link="r_ankle_pitch_link"/><child link="r_ankle_roll_link"/><origin xyz="0 0 -0.03" rpy="0 0 0"/><axis xyz="1 0 0"/><limit lower="-1.2" upper="1.2" effort="100" velocity="2"/></joint>
  <link name="torso"><inertial><origin xyz="0 0 0.2"/><mass value="15.0"/><inertia ixx="0.353125" ixy="0" ixz="0" iyy="0.3125" iyz="0" izz="0.265625"/></inertial></link>
  <joint name="torso_yaw" type="revolute"><parent link="pelvis"/><child link="torso"/><origin xyz="0 0 0.1" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-1.0" upper="1.0" effort="100" velocity="2"/></joint>
  <link name="neck"><inertial><origin xyz="0 0 0.03"/><mass value="0.3"/><inertia ixx="0.0001525" ixy="0" ixz="0" iyy="0.0001525" iyz="0" izz="0.000125"/></inertial></link>
  <joint name="neck_yaw" type="revolute"><parent link="torso"/><child link="neck"/><origin xyz="0 0 0.42" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-1.3" upper="1.3" effort="100" velocity="2"/></joint>
  <link name="head"><inertial><origin xyz="0 0 0.08"/><mass value="2.0"/><inertia ixx="0.0104167" ixy="0" ixz="0" iyy="0.0120667" iyz="0" izz="0.00915"/></inertial></link>
  <joint name="neck_pitch" type="revolute"><parent link="neck"/><child link="head"/><origin xyz="0 0 0.06" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-0.6" upper="0.6" effort="100" velocity="2"/></joint>
  <link name="l_arm_link1"><inertial><origin xyz="0 0 0.025"/><mass value="1.5"/><inertia ixx="0.0011125" ixy="0" ixz="0" iyy="0.0011125" iyz="0" izz="0.0016"/></inertial></link>
  <joint name="l_arm_joint1" type="revolute"><parent link="torso"/><child link="l_arm_link1"/><origin xyz="0 0.22 0.35" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-2.5" upper="2.5" effort="100" velocity="2"/></joint>
  <link name="l_arm_link2"><inertial><origin xyz="0 0 0.125"/><mass value="1.2"/><inertia ixx="0.00689" ixy="0" ixz="0" iyy="0.00689" iyz="0" izz="0.00128"/></inertial></link>
  <joint name="l_arm_joint2" type="revolute"><parent link="l_arm_link1"/><child link="l_arm_link2"/><origin xyz="0 0 0.05" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-2.5" upper="2.5" effort="100" velocity="2"/></joint>
  <link name="l_arm_link3"><inertial><origin xyz="0 0 0.025"/><mass value="1.0"/><inertia ixx="0.000741667" ixy="0" ixz="0" iyy="0.000741667" iyz="0" izz="0.00106667"/></inertial></link>
  <joint name="l_arm_joint3" type="revolute"><parent link="l_arm_link2"/><child link="l_arm_link3"/><origin xyz="0 0 0.25" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-2.5" upper="2.5" effort="100" velocity="2"/></joint>
  <link name="l_arm_link4"><inertial><origin xyz="0 0 0.11"/><mass value="0.8"/><inertia ixx="0.00365333" ixy="0" ixz="0" iyy="0.00365333" iyz="0" izz="0.000853333"/></inertial></link>
  <joint name="l_arm_joint4" type="revolute"><parent link="l_arm_link3"/><child link="l_arm_link4"/><origin xyz="0 0 0.05" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-2.5" upper="2.5" effort="100" velocity="2"/></joint>
  <link name="l_arm_link5"><inertial><origin xyz="0 0 0.025"/><mass value="0.5"/><inertia ixx="0.000370833" ixy="0" ixz="0" iyy="0.000370833" iyz="0" izz="0.000533333"/></inertial></link>
  <joint name="l_arm_joint5" type="revolute"><parent link="l_arm_link4"/><child link="l_arm_link5"/><origin xyz="0 0 0.22" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-2.5" upper="2.5" effort="100" velocity="2"/></joint>
  <link name="l_arm_link6"><inertial><origin xyz="0 0 0.025"/><mass value="0.3"/><inertia ixx="0.0002225" ixy="0" ixz="0" iyy="0.0002225" iyz="0" izz="0.00032"/></inertial></link>
  <joint name="l_arm_joint6" type="revolute"><parent link="l_arm_link5"/><child link="l_arm_link6"/><origin xyz="0 0 0.05" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-2.5" upper="2.5" effort="100" velocity="2"/></joint>
  <link name="l_arm_link7"><inertial><origin xyz="0 0 0.02"/><mass value="0.2"/><inertia ixx="0.000133333" ixy="0" ixz="0" iyy="0.000133333" iyz="0" izz="0.000213333"/></inertial></link>
  <joint name="l_arm_joint7" type="revolute"><parent link="l_arm_link6"/><child link="l_arm_link7"/><origin xyz="0 0 0.05" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-2.5" upper="2.5" effort="100" velocity="2"/></joint>
  <link name="l_hand"><inertial><origin xyz="0 0 0.03"/><mass value="0.15"/><inertia ixx="5.625e-05" ixy="0" ixz="0" iyy="0.00010625" iyz="0" izz="7.25e-05"/></inertial></link>
  <joint name="l_hand_fixed" type="fixed"><parent link="l_arm_link7"/><child link="l_hand"/><origin xyz="0 0 0.04" rpy="0 0 0"/></joint>
  <link name="l_finger1_1"><inertial><origin xyz="0 0 0.0125"/><mass value="0.02"/><inertia ixx="1.28167e-06" ixy="0" ixz="0" iyy="1.28167e-06" iyz="0" izz="4.8e-07"/></inertial></link>
  <joint name="l_finger1_joint1" type="revolute"><parent link="l_hand"/><child link="l_finger1_1"/><origin xyz="-0.02 0.0 0.04" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="0.0" upper="1.4" effort="100" velocity="2"/></joint>
  <link name="l_finger1_2"><inertial><origin xyz="0 0 0.0125"/><mass value="0.02"/><inertia ixx="1.28167e-06" ixy="0" ixz="0" iyy="1.28167e-06" iyz="0" izz="4.8e-07"/></inertial></link>
  <joint name="l_finger1_joint2" type="revolute"><parent link="l_finger1_1"/><child link="l_finger1_2"/><origin xyz="0 0 0.025" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="0.0" upper="1.4" effort="100" velocity="2"/></joint>
  <link name="l_finger2_1"><inertial><origin xyz="0 0 0.0125"/><mass value="0.02"/><inertia ixx="1.28167e-06" ixy="0" ixz="0" iyy="1.28167e-06" iyz="0" izz="4.8e-07"/></inertial></link>
  <joint name="l_finger2_joint1" type="revolute"><parent link="l_hand"/><child link="l_finger2_1"/><origin xyz="0.0 0.0 0.04" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="0.0" upper="1.4" effort="100" velocity="2"/></joint>
  <link name="l_finger2_2"><inertial><origin xyz="0 0 0.0125"/><mass value="0.02"/><inertia ixx="1.28167e-06" ixy="0" ixz="0" iyy="1.28167e-06" iyz="0" izz="4.8e-07"/></inertial></link>
  <joint name="l_finger2_joint2" type="revolute"><parent link="l_finger2_1"/><child link="l_finger2_2"/><origin xyz="0 0 0.025" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="0.0" upper="1.4" effort="100" velocity="2"/></joint>
  <link name="l_finger3_1"><inertial><origin xyz="0 0 0.0125"/><mass value="0.02"/><inertia ixx="1.28167e-06" ixy="0" ixz="0" iyy="1.28167e-06" iyz="0" izz="4.8e-07"/></inertial></link>
  <joint name="l_finger3_joint1" type="revolute"><parent link="l_hand"/><child link="l_finger3_1"/><origin xyz="0.02 0.0 0.04" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="0.0" upper="1.4" effort="100" velocity="2"/></joint>
  <link name="l_finger3_2"><inertial><origin xyz="0 0 0.0125"/><mass value="0.02"/><inertia ixx="1.28167e-06" ixy="0" ixz="0" iyy="1.28167e-06" iyz="0" izz="4.8e-07"/></inertial></link>
  <joint name="l_finger3_joint2" type="revolute"><parent link="l_finger3_1"/><child link="l_finger3_2"/><origin xyz="0 0 0.025" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="0.0" upper="1.4" effort="100" velocity="2"/></joint>
  <link name="r_arm_link1"><inertial><origin xyz="0 0 0.025"/><mass value="1.5"/><inertia ixx="0.0011125" ixy="0" ixz="0" iyy="0.0011125" iyz="0" izz="0.0016"/></inertial></link>
  <joint name="r_arm_joint1" type="revolute"><parent link="torso"/><child link="r_arm_link1"/><origin xyz="0 -0.22 0.35" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-2.5" upper="2.5" effort="100" velocity="2"/></joint>
  <link name="r_arm_link2"><inertial><origin xyz="0 0 0.125"/><mass value="1.2"/><inertia ixx="0.00689" ixy="0" ixz="0" iyy="0.00689" iyz="0" izz="0.00128"/></inertial></link>
  <joint name="r_arm_joint2" type="revolute"><parent link="r_arm_link1"/><child link="r_arm_link2"/><origin xyz="0 0 0.05" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-2.5" upper="2.5" effort="100" velocity="2"/></joint>
  <link name="r_arm_link3"><inertial><origin xyz="0 0 0.025"/><mass value="1.0"/><inertia ixx="0.000741667" ixy="0" ixz="0" iyy="0.000741667" iyz="0" izz="0.00106667"/></inertial></link>
  <joint name="r_arm_joint3" type="revolute"><parent link="r_arm_link2"/><child link="r_arm_link3"/><origin xyz="0 0 0.25" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-2.5" upper="2.5" effort="100" velocity="2"/></joint>
  <link name="r_arm_link4"><inertial><origin xyz="0 0 0.11"/><mass value="0.8"/><inertia ixx="0.00365333" ixy="0" ixz="0" iyy="0.00365333" iyz="0" izz="0.000853333"/></inertial></link>
  <joint name="r_arm_joint4" type="revolute"><parent link="r_arm_link3"/><child link="r_arm_link4"/><origin xyz="0 0 0.05" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-2.5" upper="2.5" effort="100" velocity="2"/></joint>
  <link name="r_arm_link5"><inertial><origin xyz="0 0 0.025"/><mass value="0.5"/><inertia ixx="0.000370833" ixy="0" ixz="0" iyy="0.000370833" iyz="0" izz="0.000533333"/></inertial></link>
  <joint name="r_arm_joint5" type="revolute"><parent link="r_arm_link4"/><child link="r_arm_link5"/><origin xyz="0 0 0.22" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-2.5" upper="2.5" effort="100" velocity="2"/></joint>
  <link name="r_arm_link6"><inertial><origin xyz="0 0 0.025"/><mass value="0.3"/><inertia ixx="0.0002225" ixy="0" ixz="0" iyy="0.0002225" iyz="0" izz="0.00032"/></inertial></link>
  <joint name="r_arm_joint6" type="revolute"><parent link="r_arm_link5"/><child link="r_arm_link6"/><origin xyz="0 0 0.05" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-2.5" upper="2.5" effort="100" velocity="2"/></joint>
  <link name="r_arm_link7"><inertial><origin xyz="0 0 0.02"/><mass value="0.2"/><inertia ixx="0.000133333" ixy="0" ixz="0" iyy="0.000133333" iyz="0" izz="0.000213333"/></inertial></link>
  <joint name="r_arm_joint7" type="revolute"><parent link="r_arm_link6"/><child link="r_arm_link7"/><origin xyz="0 0 0.05" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-2.5" upper="2.5" effort="100" velocity="2"/></joint>
  <link name="r_hand"><inertial><origin xyz="0 0 0.03"/><mass value="0.15"/><inertia ixx="5.625e-05" ixy="0" ixz="0" iyy="0.00010625" iyz="0" izz="7.25e-05"/></inertial></link>
  <joint name="r_hand_fixed" type="fixed"><parent link="r_arm_link7"/><child link="r_hand"/><origin xyz="0 0 0.04" rpy="0 0 0"/></joint>
  <link name="r_finger1_1"><inertial><origin xyz="0 0 0.0125"/><mass value="0.02"/><inertia ixx="1.28167e-06" ixy="0" ixz="0" iyy="1.28167e-06" iyz="0" izz="4.8e-07"/></inertial></link>
  <joint name="r_finger1_joint1" type="revolute"><parent link="r_hand"/><child link="r_finger1_1"/><origin xyz="-0.02 0.0 0.04" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="0.0" upper="1.4" effort="100" velocity="2"/></joint>
  <link name="r_finger1_2"><inertial><origin xyz="0 0 0.0125"/><mass value="0.02"/><inertia ixx="1.28167e-06" ixy="0" ixz="0" iyy="1.28167e-06" iyz="0" izz="4.8e-07"/></inertial></link>
  <joint name="r_finger1_joint2" type="revolute"><parent link="r_finger1_1"/><child link="r_finger1_2"/><origin xyz="0 0 0.025" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="0.0" upper="1.4" effort="100" velocity="2"/></joint>
  <link name="r_finger2_1"><inertial><origin xyz="0 0 0.0125"/><mass value="0.02"/><inertia ixx="1.28167e-06" ixy="0" ixz="0" iyy="1.28167e-06" iyz="0" izz="4.8e-07"/></inertial></link>
  <joint name="r_finger2_joint1" type="revolute"><parent link="r_hand"/><child link="r_finger2_1"/><origin xyz="0.0 0.0 0.04" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="0.0" upper="1.4" effort="100" velocity="2"/></joint>
  <link name="r_finger2_2"><inertial><origin xyz="0 0 0.0125"/><mass value="0.02"/><inertia ixx="1.28167e-06" ixy="0" ixz="0" iyy="1.28167e-06" iyz="0" izz="4.8e-07"/></inertial></link>
  <joint name="r_finger2_joint2" type="revolute"><parent link="r_finger2_1"/><child link="r_finger2_2"/><origin xyz="0 0 0.025" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="0.0" upper="1.4" effort="100" velocity="2"/></joint>
  <link name="r_finger3_1"><inertial><origin xyz="0 0 0.0125"/><mass value="0.02"/><inertia ixx="1.28167e-06" ixy="0" ixz="0" iyy="1.28167e-06" iyz="0" izz="4.8e-07"/></inertial></link>
  <joint name="r_finger3_joint1" type="revolute"><parent link="r_hand"/><child link="r_finger3_1"/><origin xyz="0.02 0.0 0.04" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="0.0" upper="1.4" effort="100" velocity="2"/></joint>
  <link name="r_finger3_2"><inertial><origin xyz="0 0 0.0125"/><mass value="0.02"/><inertia ixx="1.28167e-06" ixy="0" ixz="0" iyy="1.28167e-06" iyz="0" izz="4.8e-07"/></inertial></link>
  <joint name="r_finger3_joint2" type="revolute"><parent link="r_finger3_1"/><child link="r_finger3_2"/><origin xyz="0 0 0.025" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="0.0" upper="1.4" effort="100" velocity="2"/></joint>
</robot>
