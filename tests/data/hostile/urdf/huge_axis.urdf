<?xml version="1.0"?>
<!-- valid: the axis 0 0 1e155 is the z axis (its squared norm overflows; normalisation must not) -->
<robot name="r">
  <link name="base"/>
  <link name="a"><inertial><origin xyz="0.1 0 0"/><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="a"/><axis xyz="0 0 1e155"/><limit lower="-3" upper="3" effort="10" velocity="1"/></joint>
</robot>
