<?xml version="1.0"?>
<!-- Defect: a URDF+ <coupling> of j3 to j2, a linear relation between joint variables that is not read: without it the joints would run uncoupled. -->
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
  <coupling name="c1" type="linear">
    <leader joint="j2"/>
    <follower joint="j3" ratio="-1" offset="0"/>
  </coupling>
</robot>
