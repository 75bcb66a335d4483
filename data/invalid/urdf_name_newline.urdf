<?xml version="1.0"?>
<!-- Defect: the name of link coupler holds a newline (&#10;), used consistently; it could forge a line of the diagnostics. -->
<robot name="fourbar">
  <link name="base"/>
  <link name="crank"/>
  <link name="cou&#10;pler">
    <inertial>
      <origin xyz="1.5 0 0"/>
      <mass value="1.5"/>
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
    <child link="cou&#10;pler"/>
    <origin xyz="1 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>
  <joint name="j3" type="continuous">
    <parent link="cou&#10;pler"/>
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
