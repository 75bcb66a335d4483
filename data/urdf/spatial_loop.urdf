<?xml version="1.0"?>
<!-- A spatial single-loop mechanism with seven one-degree-of-freedom joints (six revolute, one
     prismatic) and skew axes: mobility 7 - 6 = 1, so driving j1 determines the six others. The
     chain base -> b1 -> ... -> b6 is the URDF tree; the URDF+ <loop> "j7" closes it from b6 back
     to the base, at the place where the tree puts the far end of b6 when j1..j6 are at
     (20 deg, 30 deg, 0.5 m, 40 deg, -60 deg, 25 deg), in m and rad. URDF link frames sit at the
     joint that carries the link; spatial_loop_twin.json is the same mechanism with the links in
     Denavit-Hartenberg form (frames at the distal end). The inertials are written in the DH
     orientation of each link, hence the rotated inertial origins (rpy = alpha 0 0). -->
<robot name="spatial_loop">
  <link name="base"/>
  <link name="b1">
    <inertial>
      <origin xyz="0.2 0 0.05" rpy="1.5707963267948966 0 0"/>
      <mass value="2"/>
      <inertia ixx="0.02" ixy="0" ixz="0.001" iyy="0.03" iyz="0" izz="0.03"/>
    </inertial>
  </link>
  <link name="b2">
    <inertial>
      <origin xyz="0.4 0 0.05" rpy="0 0 0"/>
      <mass value="3"/>
      <inertia ixx="0.01" ixy="0.002" ixz="0" iyy="0.17" iyz="-0.001" izz="0.17"/>
    </inertial>
  </link>
  <link name="b3">
    <inertial>
      <origin xyz="0.1 -0.2 0" rpy="-1.5707963267948966 0 0"/>
      <mass value="1"/>
      <inertia ixx="0.015" ixy="0" ixz="0" iyy="0.015" iyz="0" izz="0.002"/>
    </inertial>
  </link>
  <link name="b4">
    <inertial>
      <origin xyz="0 0 0.03" rpy="1.5707963267948966 0 0"/>
      <mass value="0.8"/>
      <inertia ixx="0.002" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.002"/>
    </inertial>
  </link>
  <link name="b5">
    <inertial>
      <origin xyz="0.15 0 0" rpy="-1.5707963267948966 0 0"/>
      <mass value="0.6"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.005" iyz="0" izz="0.005"/>
    </inertial>
  </link>
  <link name="b6">
    <inertial>
      <origin xyz="0.1 0.007071067811865478 0.021213203435596427" rpy="0.7853981633974483 0 0"/>
      <mass value="0.4"/>
      <inertia ixx="0.001" ixy="0.0003" ixz="-0.0002" iyy="0.002" iyz="0.0001" izz="0.0025"/>
    </inertial>
  </link>
  <joint name="j1" type="continuous">
    <parent link="base"/>
    <child link="b1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>
  <joint name="j2" type="revolute">
    <parent link="b1"/>
    <child link="b2"/>
    <origin xyz="0.4 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.2" upper="3.2" effort="50" velocity="5"/>
  </joint>
  <joint name="j3" type="prismatic">
    <parent link="b2"/>
    <child link="b3"/>
    <origin xyz="0.8 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.5" upper="2" effort="100" velocity="1"/>
  </joint>
  <joint name="j4" type="revolute">
    <parent link="b3"/>
    <child link="b4"/>
    <origin xyz="0.1 0 0" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.2" upper="3.2" effort="50" velocity="5"/>
  </joint>
  <joint name="j5" type="revolute">
    <parent link="b4"/>
    <child link="b5"/>
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.2" upper="3.2" effort="50" velocity="5"/>
  </joint>
  <joint name="j6" type="revolute">
    <parent link="b5"/>
    <child link="b6"/>
    <origin xyz="0.3 0 0" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.2" upper="3.2" effort="50" velocity="5"/>
  </joint>
  <loop name="j7" type="revolute">
    <predecessor link="b6">
      <origin xyz="0.2 0 0" rpy="0.7853981633974483 0 0"/>
    </predecessor>
    <successor link="base">
      <origin xyz="1.5058788279438962 0.24951164309635676 0.1540553891517516" rpy="0.7132694446421054 0.6970905848924687 1.2799684102809268"/>
    </successor>
    <axis xyz="0 0 1"/>
  </loop>
</robot>
