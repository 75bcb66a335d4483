<?xml version="1.0"?>
<!-- Defect: the rocker's ground pivot is a URDF+ <loop_joint type="planar">, a type of closing joint not read yet. -->
<robot name="fourbar">
  <link name="base"/>
  <link name="crank"/>
  <link name="coupler"/>
  <link name="rocker"/>
  <joint name="j1" type="continuous">
    <parent link="base"/>
    <child link="crank"/>
    <axis xyz="0 0 1"/>
  </joint>
  <joint name="j2" type="continuous">
    <parent link="crank"/>
    <child link="coupler"/>
    <origin xyz="1 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>
  <joint name="j3" type="continuous">
    <parent link="coupler"/>
    <child link="rocker"/>
    <origin xyz="3 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>
  <loop_joint name="j4" type="planar">
    <link1 link="rocker" xyz="2.5 0 0"/>
    <link2 link="base" xyz="-2 0 0"/>
  </loop_joint>
</robot>
