<?xml version="1.0"?>
<!-- Defect: j3 has a <mimic> of j2, a coupling that is not read: without it the joints would run uncoupled. -->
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
    <mimic joint="j2" multiplier="-1" offset="0"/>
  </joint>
</robot>
