<?xml version="1.0"?>
<!-- defect: joint j1 has a limit with lower 1 above upper -1 -->
<robot name="r">
  <link name="base"><inertial><origin xyz="0.1 0 0"/><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <link name="a"><inertial><origin xyz="0.1 0 0"/><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="a"/><origin xyz="0.2 0 0"/><axis xyz="0 0 1"/><limit lower="1" upper="-1" effort="10" velocity="1"/></joint>
</robot>
