<?xml version="1.0"?>
<!-- defect: a link name with a line break in it, which would split every message naming it -->
<robot name="r">
  <link name="base"/>
  <link name="a
b"/>
  <joint name="j1" type="continuous"><parent link="base"/><child link="a
b"/></joint>
</robot>
