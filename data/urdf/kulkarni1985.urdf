<?xml version="1.0"?>
<!-- The mixed-loop robot of R. Kulkarni, "Mixed-Loop Robot: Kinematic and Dynamic Analysis"
     (MS thesis, Oklahoma State University, 1985), Appendix B, as reconstructed in
     reference/appendix_b/params.json: a planar five-bar (joints 2, 3, 4, 10, 11) on a base joint 1,
     carrying an open chain 6-7-8 on the ternary link 4/5.

     Units: the thesis works in inches and degrees with g = 32.2. URDF requires meters and
     radians; the numbers here are the thesis's numbers unchanged, so read this file as a
     unit-free mechanism (every length in "inches written as meters"; kulkarni1985.json keeps
     g = 32.2 for the same reason). Angles are in the run configuration (degrees).

     Link and joint names are the thesis's numbers. The link frames are URDF frames: each sits at
     the joint that carries the link, x along the link (the thesis's Denavit-Hartenberg frames sit
     at the distal end, so a point at DH x = p is at URDF x = p + a, with a the link length).
     Joint 11 closes the five-bar: it is the URDF+ <loop> below, from link 10 to link 1.
     Masses: 10 for every link, centre of mass 2 from the distal end, Izz = 1 (the values
     identified for links 6-8 and presumed for the others, see params.json). -->
<robot name="kulkarni1985">
  <link name="base"/>
  <link name="1">
    <inertial>
      <origin xyz="1 0 0"/>
      <mass value="10"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="1"/>
    </inertial>
  </link>
  <link name="2">
    <inertial>
      <origin xyz="0 0 0"/>
      <mass value="10"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="1"/>
    </inertial>
  </link>
  <link name="3">
    <inertial>
      <origin xyz="2 0 0"/>
      <mass value="10"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="1"/>
    </inertial>
  </link>
  <link name="4">
    <inertial>
      <origin xyz="2 0 0"/>
      <mass value="10"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="1"/>
    </inertial>
  </link>
  <link name="10">
    <inertial>
      <origin xyz="2 0 0"/>
      <mass value="10"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="1"/>
    </inertial>
  </link>
  <link name="5">
    <inertial>
      <origin xyz="0.75 0 0"/>
      <mass value="10"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="1"/>
    </inertial>
  </link>
  <link name="6">
    <inertial>
      <origin xyz="1.45 0 0"/>
      <mass value="10"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="1"/>
    </inertial>
  </link>
  <link name="7">
    <inertial>
      <origin xyz="0 0 0"/>
      <mass value="10"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="1"/>
    </inertial>
  </link>
  <link name="8">
    <inertial>
      <origin xyz="0.5 0 0"/>
      <mass value="10"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="1"/>
    </inertial>
  </link>
  <joint name="1" type="continuous">
    <parent link="base"/>
    <child link="1"/>
    <origin xyz="0 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>
  <joint name="2" type="continuous">
    <parent link="1"/>
    <child link="2"/>
    <origin xyz="3 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>
  <joint name="3" type="continuous">
    <parent link="2"/>
    <child link="3"/>
    <origin xyz="2 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>
  <joint name="4" type="continuous">
    <parent link="3"/>
    <child link="4"/>
    <origin xyz="4 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>
  <joint name="10" type="continuous">
    <parent link="4"/>
    <child link="10"/>
    <origin xyz="4 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>
  <!-- Joint 5 is rigid: links 4 and 5 are the two parts of the ternary link. -->
  <joint name="5" type="fixed">
    <parent link="4"/>
    <child link="5"/>
    <origin xyz="4 0 0"/>
  </joint>
  <joint name="6" type="continuous">
    <parent link="5"/>
    <child link="6"/>
    <origin xyz="2.75 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>
  <joint name="7" type="continuous">
    <parent link="6"/>
    <child link="7"/>
    <origin xyz="3.45 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>
  <joint name="8" type="continuous">
    <parent link="7"/>
    <child link="8"/>
    <origin xyz="2 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>
  <!-- Joint 11 (A11 in the thesis, a = 2): at the far end of link 10, and 1 from the base joint on
       link 1 (link 1 is 3 long, and A11 ends at its distal end, 2 beyond joint 11). -->
  <loop name="11" type="continuous">
    <predecessor link="10">
      <origin xyz="4 0 0" rpy="0 0 0"/>
    </predecessor>
    <successor link="1">
      <origin xyz="1 0 0" rpy="0 0 0"/>
    </successor>
    <axis xyz="0 0 1"/>
  </loop>
</robot>
