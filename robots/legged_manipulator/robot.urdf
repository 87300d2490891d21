<?xml version="1.0"?>
<!--
  Legged manipulator: a conformance robot of the vdc project (not a real machine).
  A body on four 3-joint legs, plus a 6-joint arm with a telescoping (prismatic) joint.
  It deliberately mixes what loaders get wrong: joint axes that are not coordinate axes,
  negative axes, continuous joints with and without <limit>, chains of fixed joints through
  massless links, and a moving link with no <inertial> element. See README.md.
-->
<robot name="legged_manipulator">

  <!-- body: 12 kg box 0.6 x 0.3 x 0.15 m -->
  <link name="body">
    <inertial>
      <origin xyz="0.02 0 0.01" rpy="0 0 0"/>
      <mass value="12"/>
      <inertia ixx="0.1125" ixy="0" ixz="0" iyy="0.3825" iyz="0" izz="0.45"/>
    </inertial>
  </link>

  <!-- ===== leg fl: hip roll, hip pitch, knee ===== -->
  <joint name="fl_hip_roll" type="revolute">
    <parent link="body"/>
    <child link="fl_hip"/>
    <origin xyz="0.25 0.12 -0.03" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.8" upper="0.8" effort="40" velocity="12"/>
  </joint>
  <link name="fl_hip">
    <inertial>
      <origin xyz="-0.01 0.02 0" rpy="0 0 0"/>
      <mass value="1.1"/>
      <inertia ixx="0.000670131" ixy="0" ixz="4.99754e-05" iyy="0.000916667" iyz="0" izz="0.000906536"/>
    </inertial>
  </link>
  <joint name="fl_hip_pitch" type="revolute">
    <parent link="fl_hip"/>
    <child link="fl_thigh"/>
    <origin xyz="0 0.06 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.6" upper="1.6" effort="40" velocity="12"/>
  </joint>
  <link name="fl_thigh">
    <inertial>
      <origin xyz="0.005 0.004 -0.11" rpy="0 0 0"/>
      <mass value="1.6"/>
      <inertia ixx="0.00858713" ixy="3.98668e-05" ixz="-0.000792692" iyy="0.00864668" iyz="0.000397339" izz="0.000766185"/>
    </inertial>
  </link>
  <joint name="fl_knee" type="revolute">
    <parent link="fl_thigh"/>
    <child link="fl_shin"/>
    <origin xyz="0 0 -0.25" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.6" upper="-0.1" effort="60" velocity="12"/>
  </joint>
  <link name="fl_shin">
    <inertial>
      <origin xyz="0.003 0 -0.12" rpy="0 0 0"/>
      <mass value="0.35"/>
      <inertia ixx="0.00184472" ixy="-4.45807e-07" ixz="-8.92356e-05" iyy="0.00184912" iyz="-8.95343e-06" izz="5.69879e-05"/>
    </inertial>
  </link>
  <joint name="fl_foot_joint" type="fixed">
    <parent link="fl_shin"/>
    <child link="fl_foot"/>
    <origin xyz="0 0 -0.25" rpy="0 0 0"/>
  </joint>
  <link name="fl_foot"/>

  <!-- ===== leg fr: hip roll, hip pitch, knee ===== -->
  <joint name="fr_hip_roll" type="revolute">
    <parent link="body"/>
    <child link="fr_hip"/>
    <origin xyz="0.25 -0.12 -0.03" rpy="0 0 0"/>
    <axis xyz="-1 0 0"/>
    <limit lower="-0.8" upper="0.8" effort="40" velocity="12"/>
  </joint>
  <link name="fr_hip">
    <inertial>
      <origin xyz="-0.01 -0.02 0" rpy="0 0 0"/>
      <mass value="1.1"/>
      <inertia ixx="0.000670131" ixy="0" ixz="4.99754e-05" iyy="0.000916667" iyz="0" izz="0.000906536"/>
    </inertial>
  </link>
  <joint name="fr_hip_pitch" type="revolute">
    <parent link="fr_hip"/>
    <child link="fr_thigh"/>
    <origin xyz="0 -0.06 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.6" upper="1.6" effort="40" velocity="12"/>
  </joint>
  <link name="fr_thigh">
    <inertial>
      <origin xyz="0.005 0.004 -0.11" rpy="0 0 0"/>
      <mass value="1.6"/>
      <inertia ixx="0.00858713" ixy="3.98668e-05" ixz="-0.000792692" iyy="0.00864668" iyz="0.000397339" izz="0.000766185"/>
    </inertial>
  </link>
  <joint name="fr_knee" type="revolute">
    <parent link="fr_thigh"/>
    <child link="fr_shin"/>
    <origin xyz="0 0 -0.25" rpy="-0.9273 0 0"/>
    <axis xyz="0 0.6 0.8"/>
    <limit lower="-2.6" upper="-0.1" effort="60" velocity="12"/>
  </joint>
  <link name="fr_shin">
    <inertial>
      <origin xyz="0.003 0 -0.12" rpy="0 0 0"/>
      <mass value="0.35"/>
      <inertia ixx="0.00184472" ixy="-4.45807e-07" ixz="-8.92356e-05" iyy="0.00184912" iyz="-8.95343e-06" izz="5.69879e-05"/>
    </inertial>
  </link>
  <joint name="fr_foot_joint" type="fixed">
    <parent link="fr_shin"/>
    <child link="fr_foot"/>
    <origin xyz="0 0 -0.25" rpy="0 0 0"/>
  </joint>
  <link name="fr_foot"/>

  <!-- ===== leg rl: hip roll, hip pitch, knee ===== -->
  <joint name="rl_hip_roll" type="revolute">
    <parent link="body"/>
    <child link="rl_hip"/>
    <origin xyz="-0.25 0.12 -0.03" rpy="0 0 0.1"/>
    <axis xyz="0.96 0 0.28"/>
    <limit lower="-0.8" upper="0.8" effort="40" velocity="12"/>
  </joint>
  <link name="rl_hip">
    <inertial>
      <origin xyz="-0.01 0.02 0" rpy="0 0 0"/>
      <mass value="1.1"/>
      <inertia ixx="0.000670131" ixy="0" ixz="4.99754e-05" iyy="0.000916667" iyz="0" izz="0.000906536"/>
    </inertial>
  </link>
  <joint name="rl_hip_pitch" type="revolute">
    <parent link="rl_hip"/>
    <child link="rl_thigh"/>
    <origin xyz="0 0.06 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.6" upper="1.6" effort="40" velocity="12"/>
  </joint>
  <link name="rl_thigh">
    <inertial>
      <origin xyz="0.005 0.004 -0.11" rpy="0 0 0"/>
      <mass value="1.6"/>
      <inertia ixx="0.00858713" ixy="3.98668e-05" ixz="-0.000792692" iyy="0.00864668" iyz="0.000397339" izz="0.000766185"/>
    </inertial>
  </link>
  <joint name="rl_knee" type="revolute">
    <parent link="rl_thigh"/>
    <child link="rl_shin"/>
    <origin xyz="0 0 -0.25" rpy="0 0.3 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.6" upper="-0.1" effort="60" velocity="12"/>
  </joint>
  <link name="rl_shin">
    <inertial>
      <origin xyz="0.003 0 -0.12" rpy="0 0 0"/>
      <mass value="0.35"/>
      <inertia ixx="0.00184472" ixy="-4.45807e-07" ixz="-8.92356e-05" iyy="0.00184912" iyz="-8.95343e-06" izz="5.69879e-05"/>
    </inertial>
  </link>
  <joint name="rl_foot_joint" type="fixed">
    <parent link="rl_shin"/>
    <child link="rl_foot"/>
    <origin xyz="0 0 -0.25" rpy="0 0 0"/>
  </joint>
  <link name="rl_foot"/>

  <!-- ===== leg rr: hip roll, hip pitch, knee ===== -->
  <joint name="rr_hip_roll" type="revolute">
    <parent link="body"/>
    <child link="rr_hip"/>
    <origin xyz="-0.25 -0.12 -0.03" rpy="0.05 0 -0.1"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.8" upper="0.8" effort="40" velocity="12"/>
  </joint>
  <link name="rr_hip">
    <inertial>
      <origin xyz="-0.01 -0.02 0" rpy="0 0 0"/>
      <mass value="1.1"/>
      <inertia ixx="0.000670131" ixy="0" ixz="4.99754e-05" iyy="0.000916667" iyz="0" izz="0.000906536"/>
    </inertial>
  </link>
  <joint name="rr_hip_pitch" type="revolute">
    <parent link="rr_hip"/>
    <child link="rr_thigh"/>
    <origin xyz="0 -0.06 0" rpy="0 0 0"/>
    <axis xyz="0 0.6 0.8"/>
    <limit lower="-1.6" upper="1.6" effort="40" velocity="12"/>
  </joint>
  <link name="rr_thigh">
    <inertial>
      <origin xyz="0.005 0.004 -0.11" rpy="0 0 0"/>
      <mass value="1.6"/>
      <inertia ixx="0.00858713" ixy="3.98668e-05" ixz="-0.000792692" iyy="0.00864668" iyz="0.000397339" izz="0.000766185"/>
    </inertial>
  </link>
  <joint name="rr_knee" type="revolute">
    <parent link="rr_thigh"/>
    <child link="rr_shin"/>
    <origin xyz="0 0 -0.25" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-2.6" upper="-0.1" effort="60" velocity="12"/>
  </joint>
  <link name="rr_shin">
    <inertial>
      <origin xyz="0.003 0 -0.12" rpy="0 0 0"/>
      <mass value="0.35"/>
      <inertia ixx="0.00184472" ixy="-4.45807e-07" ixz="-8.92356e-05" iyy="0.00184912" iyz="-8.95343e-06" izz="5.69879e-05"/>
    </inertial>
  </link>
  <joint name="rr_ankle_joint" type="fixed">  <!-- fixed chain: shin -> ankle (massless) -> foot -->
    <parent link="rr_shin"/>
    <child link="rr_ankle"/>
    <origin xyz="0 0 -0.15" rpy="0 0.2 0"/>
  </joint>
  <link name="rr_ankle"/>
  <joint name="rr_foot_joint" type="fixed">
    <parent link="rr_ankle"/>
    <child link="rr_foot"/>
    <origin xyz="0 0 -0.1" rpy="0 -0.2 0"/>
  </joint>
  <!-- foot pad with mass, beyond a massless link -->
  <link name="rr_foot">
    <inertial>
      <origin xyz="0 0 -0.01" rpy="0 0 0"/>
      <mass value="0.08"/>
      <inertia ixx="2.13333e-05" ixy="0" ixz="0" iyy="2.13333e-05" iyz="0" izz="2.13333e-05"/>
    </inertial>
  </link>

  <!-- ===== arm: fixed mount chain, then 6 joints (joint 3 telescopes) ===== -->
  <joint name="arm_mount_joint" type="fixed">  <!-- fixed chain: body -> mount (massless) -> adapter -->
    <parent link="body"/>
    <child link="arm_mount"/>
    <origin xyz="0.18 0 0.075" rpy="0 0 0.2"/>
  </joint>
  <link name="arm_mount"/>
  <joint name="arm_adapter_joint" type="fixed">
    <parent link="arm_mount"/>
    <child link="arm_adapter"/>
    <origin xyz="0 0 0.02" rpy="0 0 -0.2"/>
  </joint>
  <link name="arm_adapter">
    <inertial>
      <origin xyz="0 0 0.01" rpy="0 0 0"/>
      <mass value="0.3"/>
      <inertia ixx="0.00017" ixy="0" ixz="0" iyy="0.00017" iyz="0" izz="0.00032"/>
    </inertial>
  </link>
  <joint name="arm_joint1" type="continuous">  <!-- turret yaw, continuous, with effort/velocity limits -->
    <parent link="arm_adapter"/>
    <child link="arm_turret"/>
    <origin xyz="0 0 0.02" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit effort="30" velocity="3"/>
  </joint>
  <link name="arm_turret">
    <inertial>
      <origin xyz="0.01 -0.005 0.05" rpy="0 0 0"/>
      <mass value="1.4"/>
      <inertia ixx="0.00233333" ixy="0" ixz="0" iyy="0.00233333" iyz="0" izz="0.00233333"/>
    </inertial>
  </link>
  <joint name="arm_joint2" type="revolute">  <!-- shoulder pitch -->
    <parent link="arm_turret"/>
    <child link="arm_shoulder"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.5" upper="1.5" effort="30" velocity="3"/>
  </joint>
  <!-- shoulder housing: a moving link with no <inertial> (massless) -->
  <link name="arm_shoulder"/>
  <joint name="arm_joint3" type="prismatic">  <!-- telescoping boom -->
    <parent link="arm_shoulder"/>
    <child link="arm_boom"/>
    <origin xyz="0.05 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="0" upper="0.25" effort="100" velocity="0.5"/>
  </joint>
  <link name="arm_boom">
    <inertial>
      <origin xyz="0.12 0.01 -0.005" rpy="0 0 0"/>
      <mass value="1"/>
      <inertia ixx="0.000434881" ixy="-0.000363976" ixz="0" iyy="0.00769012" iyz="0" izz="0.00770833"/>
    </inertial>
  </link>
  <joint name="arm_joint4" type="revolute">  <!-- elbow, unaligned axis -->
    <parent link="arm_boom"/>
    <child link="arm_forearm"/>
    <origin xyz="0.3 0 0" rpy="0 0 0.3"/>
    <axis xyz="0 0.6 0.8"/>
    <limit lower="-2.5" upper="2.5" effort="20" velocity="3"/>
  </joint>
  <link name="arm_forearm">
    <inertial>
      <origin xyz="0.1 0.005 0.01" rpy="0 0 0"/>
      <mass value="0.7"/>
      <inertia ixx="0.000193486" ixy="0" ixz="0.000136273" iyy="0.00291667" iyz="0" izz="0.00290985"/>
    </inertial>
  </link>
  <joint name="arm_joint5" type="revolute">  <!-- wrist, unaligned axis -->
    <parent link="arm_forearm"/>
    <child link="arm_wrist"/>
    <origin xyz="0.22 0 0" rpy="0.4 0 0"/>
    <axis xyz="0.48 0.6 0.64"/>
    <limit lower="-2" upper="2" effort="10" velocity="4"/>
  </joint>
  <link name="arm_wrist">
    <inertial>
      <origin xyz="0.02 0.004 -0.003" rpy="0 0 0"/>
      <mass value="0.3"/>
      <inertia ixx="8.08881e-05" ixy="-4.38096e-06" ixz="0" iyy="0.000101612" iyz="0" izz="0.0001025"/>
    </inertial>
  </link>
  <joint name="arm_joint6" type="continuous">  <!-- wrist roll, continuous, no <limit>, negative axis -->
    <parent link="arm_wrist"/>
    <child link="arm_flange"/>
    <origin xyz="0.05 0 0" rpy="0 1.5708 0"/>
    <axis xyz="0 0 -1"/>
  </joint>
  <link name="arm_flange">
    <inertial>
      <origin xyz="0 0.002 0.01" rpy="0 0 0"/>
      <mass value="0.15"/>
      <inertia ixx="2.5e-05" ixy="0" ixz="0" iyy="2.5e-05" iyz="0" izz="4e-05"/>
    </inertial>
  </link>
  <joint name="arm_tool_joint" type="fixed">
    <parent link="arm_flange"/>
    <child link="arm_tool"/>
    <origin xyz="0 0 0.06" rpy="0 0 0"/>
  </joint>
  <link name="arm_tool"/>

</robot>
