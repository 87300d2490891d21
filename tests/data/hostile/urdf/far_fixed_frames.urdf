<?xml version="1.0"?>
<!-- defect: two fixed joints of 1e308 m each: the composed placement of the second overflows -->
<robot name="r">
  <link name="base"/>
  <link name="a"/>
  <link name="b"/>
  <joint name="f1" type="fixed"><parent link="base"/><child link="a"/><origin xyz="1e308 0 0"/></joint>
  <joint name="f2" type="fixed"><parent link="a"/><child link="b"/><origin xyz="1e308 0 0"/></joint>
</robot>
