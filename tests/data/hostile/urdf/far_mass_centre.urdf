<?xml version="1.0"?>
<!-- defect: a 1 kg link with its mass centre 1e200 m from its frame: m |c|^2 overflows -->
<robot name="r">
  <link name="base"/>
  <link name="a"><inertial><origin xyz="0 1e200 0"/><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="a"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="10" velocity="1"/></joint>
</robot>
