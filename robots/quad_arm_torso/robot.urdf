<?xml version="1.0"?>
<!--
  Quad-arm torso: a test robot of the vdc project (not a real machine).
  A torso with four 7-joint spatial arms mounted at four of its corners, each pointing
  a different way; 28 revolute joints. Arm joints follow a common 7-DoF layout:
  shoulder yaw / pitch / roll, elbow, wrist yaw / pitch / roll. The four arms share
  geometry; their masses and inertias are scaled by 1.00 / 0.95 / 1.10 / 1.05.
  Link inertias come from solid boxes, turned by a small rotation so that the products
  of inertia are non-zero. See README.md.
-->
<robot name="quad_arm_torso">

  <!-- torso: 30 kg box 0.5 x 0.4 x 0.7 m; the root link (welded to the world for fixed-base use) -->
  <link name="torso">
    <inertial>
      <origin xyz="0.01 0 0.02" rpy="0 0 0"/>
      <mass value="30"/>
      <inertia ixx="1.62556" ixy="-0.0112313" ixz="0" iyy="1.84944" iyz="0" izz="1.025"/>
    </inertial>
  </link>

  <!-- ===== arm 1 ===== -->
  <joint name="arm1_joint1" type="revolute">  <!-- shoulder yaw -->
    <parent link="torso"/>
    <child link="arm1_link1"/>
    <origin xyz="0.186228 0.244521 0.318118" rpy="-1.2 0 0.3"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9" upper="2.9" effort="87" velocity="2.2"/>
  </joint>
  <link name="arm1_link1">
    <inertial>
      <origin xyz="0.004 -0.012 0.07" rpy="0 0 0"/>
      <mass value="2.7"/>
      <inertia ixx="0.0084825" ixy="0" ixz="0" iyy="0.00847491" iyz="0.000151622" izz="0.00545259"/>
    </inertial>
  </link>
  <joint name="arm1_joint2" type="revolute">  <!-- shoulder pitch -->
    <parent link="arm1_link1"/>
    <child link="arm1_link2"/>
    <origin xyz="0 0 0.13" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.8" upper="1.8" effort="87" velocity="2.2"/>
  </joint>
  <link name="arm1_link2">
    <inertial>
      <origin xyz="0.01 0.015 0.05" rpy="0 0 0"/>
      <mass value="2.4"/>
      <inertia ixx="0.00678086" ixy="0" ixz="-0.000190723" iyy="0.00592" iyz="0" izz="0.00489914"/>
    </inertial>
  </link>
  <joint name="arm1_joint3" type="revolute">  <!-- shoulder roll -->
    <parent link="arm1_link2"/>
    <child link="arm1_link3"/>
    <origin xyz="0 0 0.12" rpy="0 0 0.4"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9" upper="2.9" effort="60" velocity="2.4"/>
  </joint>
  <link name="arm1_link3">
    <inertial>
      <origin xyz="-0.008 0.01 0.14" rpy="0 0 0"/>
      <mass value="2.1"/>
      <inertia ixx="0.0151239" ixy="-1.52578e-05" ixz="0.000408122" iyy="0.0151203" iyz="0.000458785" izz="0.00286572"/>
    </inertial>
  </link>
  <joint name="arm1_joint4" type="revolute">  <!-- elbow -->
    <parent link="arm1_link3"/>
    <child link="arm1_link4"/>
    <origin xyz="0.03 0 0.3" rpy="-1.5708 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8" upper="0.2" effort="60" velocity="2.4"/>
  </joint>
  <link name="arm1_link4">
    <inertial>
      <origin xyz="-0.02 -0.06 0.012" rpy="0 0 0"/>
      <mass value="1.8"/>
      <inertia ixx="0.00473568" ixy="0.000425549" ixz="0" iyy="0.00198432" iyz="0" izz="0.0048"/>
    </inertial>
  </link>
  <joint name="arm1_joint5" type="revolute">  <!-- wrist yaw -->
    <parent link="arm1_link4"/>
    <child link="arm1_link5"/>
    <origin xyz="-0.03 -0.26 0" rpy="1.5708 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9" upper="2.9" effort="20" velocity="2.6"/>
  </joint>
  <link name="arm1_link5">
    <inertial>
      <origin xyz="0.006 0.008 0.05" rpy="0 0 0"/>
      <mass value="1.2"/>
      <inertia ixx="0.00193" ixy="0" ixz="0" iyy="0.00192053" iyz="9.43679e-05" izz="0.000989468"/>
    </inertial>
  </link>
  <joint name="arm1_joint6" type="revolute">  <!-- wrist pitch -->
    <parent link="arm1_link5"/>
    <child link="arm1_link6"/>
    <origin xyz="0 0 0.09" rpy="0 0 0.25"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1.6" upper="2" effort="20" velocity="2.6"/>
  </joint>
  <link name="arm1_link6">
    <inertial>
      <origin xyz="0 0.012 0.03" rpy="0 0 0"/>
      <mass value="0.9"/>
      <inertia ixx="0.000638472" ixy="-9.68513e-06" ixz="0" iyy="0.000734028" iyz="0" izz="0.0006375"/>
    </inertial>
  </link>
  <joint name="arm1_joint7" type="revolute">  <!-- wrist roll -->
    <parent link="arm1_link6"/>
    <child link="arm1_link7"/>
    <origin xyz="0 0 0.07" rpy="0 -0.2 -0.5"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9" upper="2.9" effort="12" velocity="3"/>
  </joint>
  <link name="arm1_link7">
    <inertial>
      <origin xyz="0.003 -0.004 0.025" rpy="0 0 0"/>
      <mass value="0.55"/>
      <inertia ixx="0.000279583" ixy="0" ixz="0" iyy="0.000279583" iyz="0" izz="0.00033"/>
    </inertial>
  </link>
  <joint name="arm1_tool_joint" type="fixed">
    <parent link="arm1_link7"/>
    <child link="arm1_tool"/>
    <origin xyz="0 0 0.08" rpy="0 0 0.7854"/>
  </joint>
  <link name="arm1_tool"/>

  <!-- ===== arm 2 ===== -->
  <joint name="arm2_joint1" type="revolute">  <!-- shoulder yaw -->
    <parent link="torso"/>
    <child link="arm2_link1"/>
    <origin xyz="0.186228 -0.244521 0.318118" rpy="1.2 0 -0.3"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9" upper="2.9" effort="87" velocity="2.2"/>
  </joint>
  <link name="arm2_link1">
    <inertial>
      <origin xyz="0.004 -0.012 0.07" rpy="0 0 0"/>
      <mass value="2.565"/>
      <inertia ixx="0.00805837" ixy="0" ixz="0" iyy="0.00805117" iyz="0.000144041" izz="0.00517996"/>
    </inertial>
  </link>
  <joint name="arm2_joint2" type="revolute">  <!-- shoulder pitch -->
    <parent link="arm2_link1"/>
    <child link="arm2_link2"/>
    <origin xyz="0 0 0.13" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.8" upper="1.8" effort="87" velocity="2.2"/>
  </joint>
  <link name="arm2_link2">
    <inertial>
      <origin xyz="0.01 0.015 0.05" rpy="0 0 0"/>
      <mass value="2.28"/>
      <inertia ixx="0.00644182" ixy="0" ixz="-0.000181186" iyy="0.005624" iyz="0" izz="0.00465418"/>
    </inertial>
  </link>
  <joint name="arm2_joint3" type="revolute">  <!-- shoulder roll -->
    <parent link="arm2_link2"/>
    <child link="arm2_link3"/>
    <origin xyz="0 0 0.12" rpy="0 0 0.4"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9" upper="2.9" effort="60" velocity="2.4"/>
  </joint>
  <link name="arm2_link3">
    <inertial>
      <origin xyz="-0.008 0.01 0.14" rpy="0 0 0"/>
      <mass value="1.995"/>
      <inertia ixx="0.0143677" ixy="-1.44949e-05" ixz="0.000387716" iyy="0.0143643" iyz="0.000435846" izz="0.00272244"/>
    </inertial>
  </link>
  <joint name="arm2_joint4" type="revolute">  <!-- elbow -->
    <parent link="arm2_link3"/>
    <child link="arm2_link4"/>
    <origin xyz="0.03 0 0.3" rpy="-1.5708 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8" upper="0.2" effort="60" velocity="2.4"/>
  </joint>
  <link name="arm2_link4">
    <inertial>
      <origin xyz="-0.02 -0.06 0.012" rpy="0 0 0"/>
      <mass value="1.71"/>
      <inertia ixx="0.0044989" ixy="0.000404272" ixz="0" iyy="0.0018851" iyz="0" izz="0.00456"/>
    </inertial>
  </link>
  <joint name="arm2_joint5" type="revolute">  <!-- wrist yaw -->
    <parent link="arm2_link4"/>
    <child link="arm2_link5"/>
    <origin xyz="-0.03 -0.26 0" rpy="1.5708 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9" upper="2.9" effort="20" velocity="2.6"/>
  </joint>
  <link name="arm2_link5">
    <inertial>
      <origin xyz="0.006 0.008 0.05" rpy="0 0 0"/>
      <mass value="1.14"/>
      <inertia ixx="0.0018335" ixy="0" ixz="0" iyy="0.00182451" iyz="8.96495e-05" izz="0.000939995"/>
    </inertial>
  </link>
  <joint name="arm2_joint6" type="revolute">  <!-- wrist pitch -->
    <parent link="arm2_link5"/>
    <child link="arm2_link6"/>
    <origin xyz="0 0 0.09" rpy="0 0 0.25"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1.6" upper="2" effort="20" velocity="2.6"/>
  </joint>
  <link name="arm2_link6">
    <inertial>
      <origin xyz="0 0.012 0.03" rpy="0 0 0"/>
      <mass value="0.855"/>
      <inertia ixx="0.000606548" ixy="-9.20087e-06" ixz="0" iyy="0.000697327" iyz="0" izz="0.000605625"/>
    </inertial>
  </link>
  <joint name="arm2_joint7" type="revolute">  <!-- wrist roll -->
    <parent link="arm2_link6"/>
    <child link="arm2_link7"/>
    <origin xyz="0 0 0.07" rpy="0 -0.2 -0.5"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9" upper="2.9" effort="12" velocity="3"/>
  </joint>
  <link name="arm2_link7">
    <inertial>
      <origin xyz="0.003 -0.004 0.025" rpy="0 0 0"/>
      <mass value="0.5225"/>
      <inertia ixx="0.000265604" ixy="0" ixz="0" iyy="0.000265604" iyz="0" izz="0.0003135"/>
    </inertial>
  </link>
  <joint name="arm2_tool_joint" type="fixed">
    <parent link="arm2_link7"/>
    <child link="arm2_tool"/>
    <origin xyz="0 0 0.08" rpy="0 0 0.7854"/>
  </joint>
  <link name="arm2_tool"/>

  <!-- ===== arm 3 ===== -->
  <joint name="arm3_joint1" type="revolute">  <!-- shoulder yaw -->
    <parent link="torso"/>
    <child link="arm3_link1"/>
    <origin xyz="0.225261 0.155121 -0.392844" rpy="0 2.6 0.2"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9" upper="2.9" effort="87" velocity="2.2"/>
  </joint>
  <link name="arm3_link1">
    <inertial>
      <origin xyz="0.004 -0.012 0.07" rpy="0 0 0"/>
      <mass value="2.97"/>
      <inertia ixx="0.00933075" ixy="0" ixz="0" iyy="0.0093224" iyz="0.000166784" izz="0.00599785"/>
    </inertial>
  </link>
  <joint name="arm3_joint2" type="revolute">  <!-- shoulder pitch -->
    <parent link="arm3_link1"/>
    <child link="arm3_link2"/>
    <origin xyz="0 0 0.13" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.8" upper="1.8" effort="87" velocity="2.2"/>
  </joint>
  <link name="arm3_link2">
    <inertial>
      <origin xyz="0.01 0.015 0.05" rpy="0 0 0"/>
      <mass value="2.64"/>
      <inertia ixx="0.00745895" ixy="0" ixz="-0.000209795" iyy="0.006512" iyz="0" izz="0.00538905"/>
    </inertial>
  </link>
  <joint name="arm3_joint3" type="revolute">  <!-- shoulder roll -->
    <parent link="arm3_link2"/>
    <child link="arm3_link3"/>
    <origin xyz="0 0 0.12" rpy="0 0 0.4"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9" upper="2.9" effort="60" velocity="2.4"/>
  </joint>
  <link name="arm3_link3">
    <inertial>
      <origin xyz="-0.008 0.01 0.14" rpy="0 0 0"/>
      <mass value="2.31"/>
      <inertia ixx="0.0166363" ixy="-1.67836e-05" ixz="0.000448934" iyy="0.0166324" iyz="0.000504663" izz="0.0031523"/>
    </inertial>
  </link>
  <joint name="arm3_joint4" type="revolute">  <!-- elbow -->
    <parent link="arm3_link3"/>
    <child link="arm3_link4"/>
    <origin xyz="0.03 0 0.3" rpy="-1.5708 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8" upper="0.2" effort="60" velocity="2.4"/>
  </joint>
  <link name="arm3_link4">
    <inertial>
      <origin xyz="-0.02 -0.06 0.012" rpy="0 0 0"/>
      <mass value="1.98"/>
      <inertia ixx="0.00520925" ixy="0.000468104" ixz="0" iyy="0.00218275" iyz="0" izz="0.00528"/>
    </inertial>
  </link>
  <joint name="arm3_joint5" type="revolute">  <!-- wrist yaw -->
    <parent link="arm3_link4"/>
    <child link="arm3_link5"/>
    <origin xyz="-0.03 -0.26 0" rpy="1.5708 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9" upper="2.9" effort="20" velocity="2.6"/>
  </joint>
  <link name="arm3_link5">
    <inertial>
      <origin xyz="0.006 0.008 0.05" rpy="0 0 0"/>
      <mass value="1.32"/>
      <inertia ixx="0.002123" ixy="0" ixz="0" iyy="0.00211258" iyz="0.000103805" izz="0.00108842"/>
    </inertial>
  </link>
  <joint name="arm3_joint6" type="revolute">  <!-- wrist pitch -->
    <parent link="arm3_link5"/>
    <child link="arm3_link6"/>
    <origin xyz="0 0 0.09" rpy="0 0 0.25"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1.6" upper="2" effort="20" velocity="2.6"/>
  </joint>
  <link name="arm3_link6">
    <inertial>
      <origin xyz="0 0.012 0.03" rpy="0 0 0"/>
      <mass value="0.99"/>
      <inertia ixx="0.000702319" ixy="-1.06536e-05" ixz="0" iyy="0.000807431" iyz="0" izz="0.00070125"/>
    </inertial>
  </link>
  <joint name="arm3_joint7" type="revolute">  <!-- wrist roll -->
    <parent link="arm3_link6"/>
    <child link="arm3_link7"/>
    <origin xyz="0 0 0.07" rpy="0 -0.2 -0.5"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9" upper="2.9" effort="12" velocity="3"/>
  </joint>
  <link name="arm3_link7">
    <inertial>
      <origin xyz="0.003 -0.004 0.025" rpy="0 0 0"/>
      <mass value="0.605"/>
      <inertia ixx="0.000307542" ixy="0" ixz="0" iyy="0.000307542" iyz="0" izz="0.000363"/>
    </inertial>
  </link>
  <joint name="arm3_tool_joint" type="fixed">
    <parent link="arm3_link7"/>
    <child link="arm3_tool"/>
    <origin xyz="0 0 0.08" rpy="0 0 0.7854"/>
  </joint>
  <link name="arm3_tool"/>

  <!-- ===== arm 4 ===== -->
  <joint name="arm4_joint1" type="revolute">  <!-- shoulder yaw -->
    <parent link="torso"/>
    <child link="arm4_link1"/>
    <origin xyz="-0.224624 -0.164776 -0.390931" rpy="0.3 -2.6 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9" upper="2.9" effort="87" velocity="2.2"/>
  </joint>
  <link name="arm4_link1">
    <inertial>
      <origin xyz="0.004 -0.012 0.07" rpy="0 0 0"/>
      <mass value="2.835"/>
      <inertia ixx="0.00890663" ixy="0" ixz="0" iyy="0.00889866" iyz="0.000159203" izz="0.00572522"/>
    </inertial>
  </link>
  <joint name="arm4_joint2" type="revolute">  <!-- shoulder pitch -->
    <parent link="arm4_link1"/>
    <child link="arm4_link2"/>
    <origin xyz="0 0 0.13" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.8" upper="1.8" effort="87" velocity="2.2"/>
  </joint>
  <link name="arm4_link2">
    <inertial>
      <origin xyz="0.01 0.015 0.05" rpy="0 0 0"/>
      <mass value="2.52"/>
      <inertia ixx="0.00711991" ixy="0" ixz="-0.000200259" iyy="0.006216" iyz="0" izz="0.00514409"/>
    </inertial>
  </link>
  <joint name="arm4_joint3" type="revolute">  <!-- shoulder roll -->
    <parent link="arm4_link2"/>
    <child link="arm4_link3"/>
    <origin xyz="0 0 0.12" rpy="0 0 0.4"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9" upper="2.9" effort="60" velocity="2.4"/>
  </joint>
  <link name="arm4_link3">
    <inertial>
      <origin xyz="-0.008 0.01 0.14" rpy="0 0 0"/>
      <mass value="2.205"/>
      <inertia ixx="0.0158801" ixy="-1.60207e-05" ixz="0.000428528" iyy="0.0158764" iyz="0.000481724" izz="0.00300901"/>
    </inertial>
  </link>
  <joint name="arm4_joint4" type="revolute">  <!-- elbow -->
    <parent link="arm4_link3"/>
    <child link="arm4_link4"/>
    <origin xyz="0.03 0 0.3" rpy="-1.5708 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8" upper="0.2" effort="60" velocity="2.4"/>
  </joint>
  <link name="arm4_link4">
    <inertial>
      <origin xyz="-0.02 -0.06 0.012" rpy="0 0 0"/>
      <mass value="1.89"/>
      <inertia ixx="0.00497247" ixy="0.000446827" ixz="0" iyy="0.00208353" iyz="0" izz="0.00504"/>
    </inertial>
  </link>
  <joint name="arm4_joint5" type="revolute">  <!-- wrist yaw -->
    <parent link="arm4_link4"/>
    <child link="arm4_link5"/>
    <origin xyz="-0.03 -0.26 0" rpy="1.5708 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9" upper="2.9" effort="20" velocity="2.6"/>
  </joint>
  <link name="arm4_link5">
    <inertial>
      <origin xyz="0.006 0.008 0.05" rpy="0 0 0"/>
      <mass value="1.26"/>
      <inertia ixx="0.0020265" ixy="0" ixz="0" iyy="0.00201656" iyz="9.90863e-05" izz="0.00103894"/>
    </inertial>
  </link>
  <joint name="arm4_joint6" type="revolute">  <!-- wrist pitch -->
    <parent link="arm4_link5"/>
    <child link="arm4_link6"/>
    <origin xyz="0 0 0.09" rpy="0 0 0.25"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1.6" upper="2" effort="20" velocity="2.6"/>
  </joint>
  <link name="arm4_link6">
    <inertial>
      <origin xyz="0 0.012 0.03" rpy="0 0 0"/>
      <mass value="0.945"/>
      <inertia ixx="0.000670395" ixy="-1.01694e-05" ixz="0" iyy="0.00077073" iyz="0" izz="0.000669375"/>
    </inertial>
  </link>
  <joint name="arm4_joint7" type="revolute">  <!-- wrist roll -->
    <parent link="arm4_link6"/>
    <child link="arm4_link7"/>
    <origin xyz="0 0 0.07" rpy="0 -0.2 -0.5"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9" upper="2.9" effort="12" velocity="3"/>
  </joint>
  <link name="arm4_link7">
    <inertial>
      <origin xyz="0.003 -0.004 0.025" rpy="0 0 0"/>
      <mass value="0.5775"/>
      <inertia ixx="0.000293563" ixy="0" ixz="0" iyy="0.000293562" iyz="0" izz="0.0003465"/>
    </inertial>
  </link>
  <joint name="arm4_tool_joint" type="fixed">
    <parent link="arm4_link7"/>
    <child link="arm4_tool"/>
    <origin xyz="0 0 0.08" rpy="0 0 0.7854"/>
  </joint>
  <link name="arm4_tool"/>

</robot>
