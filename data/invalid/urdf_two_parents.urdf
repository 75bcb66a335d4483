<?xml version="1.0"?>
<!-- Defect: link 'rocker' is the child of two <joint>s (j3 and j4): urdfdom would keep one silently; the closing one must be a <loop>. -->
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
  <joint name="j4" type="continuous">
    <parent link="base"/>
    <child link="rocker"/>
    <origin xyz="-2 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>
</robot>
