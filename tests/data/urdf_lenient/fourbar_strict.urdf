<?xml version="1.0"?>
<!-- fourbar_lenient.urdf with the material named and the limits complete: urdfdom reads it as
     it is, and mlrobot without a warning. -->
<robot name="fourbar">
  <link name="base"/>
  <link name="crank">
    <inertial>
      <origin xyz="0.5 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0.04" iyz="0" izz="0.04"/>
    </inertial>
  </link>
  <link name="coupler">
    <visual>
      <origin xyz="1.5 0 0"/>
      <geometry><box size="3 0.1 0.05"/></geometry>
      <material name="steel"><color rgba="0.6 0.6 0.65 1"/></material>
    </visual>
    <collision>
      <origin xyz="1.5 0 0"/>
      <geometry><box size="3 0.1 0.05"/></geometry>
    </collision>
    <inertial>
      <origin xyz="1.5 0.2 0"/>
      <mass value="1.5"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="1.2" iyz="0" izz="1.2"/>
    </inertial>
  </link>
  <link name="rocker">
    <inertial>
      <origin xyz="1.25 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0.55" iyz="0" izz="0.55"/>
    </inertial>
  </link>

  <joint name="j1" type="continuous">
    <parent link="base"/>
    <child link="crank"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>
  <joint name="j2" type="revolute">
    <parent link="crank"/>
    <child link="coupler"/>
    <origin xyz="1 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.3" upper="6.3" effort="100" velocity="10"/>
  </joint>
  <joint name="j3" type="revolute">
    <parent link="coupler"/>
    <child link="rocker"/>
    <origin xyz="3 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.3" upper="6.3" effort="100" velocity="10"/>
  </joint>

  <!-- The rocker's ground pivot: at the rocker's far end (2.5, 0, 0), and at (-2, 0, 0) in the
       base frame. -->
  <loop name="j4" type="continuous">
    <predecessor link="rocker">
      <origin xyz="2.5 0 0" rpy="0 0 0"/>
    </predecessor>
    <successor link="base">
      <origin xyz="-2 0 0" rpy="0 0 0"/>
    </successor>
    <axis xyz="0 0 1"/>
  </loop>
</robot>
