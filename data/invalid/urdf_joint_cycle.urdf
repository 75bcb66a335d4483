<?xml version="1.0"?>
<!-- Defect: joints j3, j5, j6 make a cycle of parent links off the tree (the parent of coupler is slider, of slider rocker, of rocker coupler); urdfdom would build it and leak it. -->
<robot name="fourbar">
  <link name="base"/>
  <link name="crank"/>
  <link name="coupler">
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
  <joint name="j3" type="continuous">
    <parent link="coupler"/>
    <child link="rocker"/>
    <origin xyz="3 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>
  <link name="slider"/>
  <joint name="j5" type="continuous">
    <parent link="rocker"/>
    <child link="slider"/>
    <axis xyz="0 0 1"/>
  </joint>
  <joint name="j6" type="continuous">
    <parent link="slider"/>
    <child link="coupler"/>
    <axis xyz="0 0 1"/>
  </joint>
</robot>
