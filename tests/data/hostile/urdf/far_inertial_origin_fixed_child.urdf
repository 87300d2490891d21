<?xml version="1.0"?>
<!-- defect: link a's mass centre lies 1e308 m away; merging the fixed child overflows the mass centre -->
<robot name="r">
  <link name="base"/>
  <link name="a"><inertial><origin xyz="1e308 0 0"/><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <link name="tool"><inertial><origin xyz="1e308 0 0"/><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="a"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="10" velocity="1"/></joint>
  <joint name="tool_fix" type="fixed"><parent link="a"/><child link="tool"/></joint>
</robot>
