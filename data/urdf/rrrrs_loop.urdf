<?xml version="1.0"?>
<!-- A spatial RRRRS loop: four revolute joints on general axes from the base, and a URDF+
     <loop_joint type="spherical"> (the form Isaac Sim writes) closing the last link to the base
     at the point P = (1.2, 0.9, 0.3), where the loop is closed at q = 0. rrrrs_loop_twin.json is
     the same mechanism written in JSON. -->
<robot name="rrrrs_loop">
  <link name="base"/>
  <link name="l1">
    <inertial><origin xyz="0.25 0.02 0.05"/><mass value="1.2"/>
      <inertia ixx="0.004" iyy="0.03" izz="0.031" ixy="0.001" ixz="-0.0005" iyz="0.0002"/></inertial>
  </link>
  <link name="l2">
    <inertial><origin xyz="0.1 0.3 -0.05"/><mass value="0.9"/>
      <inertia ixx="0.02" iyy="0.006" izz="0.021" ixy="-0.002" ixz="0.0003" iyz="0.001"/></inertial>
  </link>
  <link name="l3">
    <inertial><origin xyz="0.05 0.1 0.25"/><mass value="0.7"/>
      <inertia ixx="0.015" iyy="0.014" izz="0.003" ixy="0.0004" ixz="0.001" iyz="-0.0008"/></inertial>
  </link>
  <link name="l4">
    <inertial><origin xyz="0.2 0.05 -0.1"/><mass value="0.6"/>
      <inertia ixx="0.003" iyy="0.009" izz="0.01" ixy="0.0005" ixz="-0.0006" iyz="0.0001"/></inertial>
  </link>
  <joint name="j1" type="continuous">
    <parent link="base"/><child link="l1"/>
    <origin xyz="0 0 0"/><axis xyz="0 0 1"/>
  </joint>
  <joint name="j2" type="continuous">
    <parent link="l1"/><child link="l2"/>
    <origin xyz="0.5 0 0.1"/><axis xyz="0.2 1 0.3"/>
  </joint>
  <joint name="j3" type="continuous">
    <parent link="l2"/><child link="l3"/>
    <origin xyz="0.2 0.6 -0.1"/><axis xyz="1 0.3 -0.2"/>
  </joint>
  <joint name="j4" type="continuous">
    <parent link="l3"/><child link="l4"/>
    <origin xyz="0.1 0.2 0.5"/><axis xyz="0.3 -0.4 1"/>
  </joint>
  <loop_joint name="s" type="spherical">
    <link1 link="l4" xyz="0.4 0.1 -0.2"/>
    <link2 link="base" xyz="1.2 0.9 0.3"/>
  </loop_joint>
</robot>
