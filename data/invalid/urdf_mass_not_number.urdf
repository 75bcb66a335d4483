<?xml version="1.0"?>
<!-- Defect: the mass of link coupler is "1.5kg", not a number. -->
<robot name="fourbar">
  <link name="base"/>
  <link name="crank"/>
  <link name="coupler">
    <inertial>
      <origin xyz="1.5 0 0"/>
      <mass value="1.5kg"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="1.2" iyz="0" izz="1.2"/>
    </inertial>
  </link>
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
  <loop name="j4" type="continuous">
    <predecessor link="rocker"><origin xyz="2.5 0 0"/></predecessor>
    <successor link="base"><origin xyz="-2 0 0"/></successor>
    <axis xyz="0 0 1"/>
  </loop>
</robot>
