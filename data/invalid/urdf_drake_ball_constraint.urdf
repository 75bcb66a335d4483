<?xml version="1.0"?>
<!-- Defect: the rocker's ground pivot is Drake's <drake:ball_constraint>, a form not read: read as the open tree of its <joint>s, it would run. -->
<robot name="fourbar" xmlns:drake="http://drake.mit.edu">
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
  <drake:ball_constraint name="j4">
    <drake:ball_constraint_body_A name="rocker"/>
    <drake:ball_constraint_p_AP value="2.5 0 0"/>
    <drake:ball_constraint_body_B name="base"/>
    <drake:ball_constraint_p_BQ value="-2 0 0"/>
  </drake:ball_constraint>
</robot>
