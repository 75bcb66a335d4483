<?xml version="1.0"?>
<!-- Defect: a weld of the rocker to the base written as a <drake:weld_constraint>, a form not read: read as the open tree of its <joint>s, it would run. (Its children are abbreviated: the element alone is refused.) -->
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
  <drake:weld_constraint name="weld">
    <drake:weld_constraint_parent_body name="rocker"/>
    <drake:weld_constraint_child_body name="base"/>
  </drake:weld_constraint>
</robot>
