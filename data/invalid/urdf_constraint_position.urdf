<?xml version="1.0"?>
<!-- Defect: the rocker's ground pivot is the older URDF+ <constraint type="position"> (predecessor / successor), a form not read: read as the open tree of its <joint>s, it would run. -->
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
  <constraint name="j4" type="position">
    <predecessor link="rocker"><origin xyz="2.5 0 0"/></predecessor>
    <successor link="base"><origin xyz="-2 0 0"/></successor>
  </constraint>
</robot>
