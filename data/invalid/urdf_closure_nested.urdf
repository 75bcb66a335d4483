<?xml version="1.0"?>
<!-- Defect: an element whose name says it closes a loop (<kinematic_closure>), nested in an element of a tool's own, not read: the rule refuses such names at any depth. -->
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
  <extensions>
    <kinematic_closure name="j4" parent="rocker" child="base"/>
  </extensions>
</robot>
