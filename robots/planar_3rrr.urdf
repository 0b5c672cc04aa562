<?xml version="1.0"?>
<!-- Generate ``robots/planar_3rrr.urdf``: a planar 3-RRR parallel robot with an se2 task (x, y, θ).

Design (SI units), in the horizontal x-y plane (gravity −z, across the plane):
* actuated base revolutes on a circle of radius 0.50 m at 90°, 210°, 330°;
* proximal links 0.30 m (1.0 kg), distal links 0.30 m (0.8 kg), passive revolutes at the elbows and at
  the platform;
* a triangular platform (2.0 kg, joints on a circle of radius 0.15 m at the same angles, turned by θ);
* motors [−20, 20] N·m.

Tree: leg 1 carries the platform through its platform revolute; legs 2 and 3 end at their distal tips,
which two point closures pin to the platform's joints (the plane makes each point closure's z row
redundant: 7 tree DOF − 4 independent rows = 3).

Type-II (force) singularity: the three distal links' lines meet in one point. With the platform
centred at the origin this happens when every distal link is radial: C_i = 0.45 u(α_i + θ) with
|C_i − B_i| = 0.30, i.e. cos θ* = (0.45² + 0.50² − 0.30²)/(2·0.45·0.50), θ* = 0.634 rad (36.3°).
Path through it: robots/paths/planar_3rrr_rotation.yaml (θ from 0.30 to 1.00 rad at the centre).

Working mode: every elbow on the same side (clockwise of B_i → P_i); home x = (0, 0, 0.30). -->
<robot name="planar_3rrr">
  <link name="world">
    <visual><origin xyz="0.000000 0.500000 -0.02"/><geometry><cylinder radius="0.04" length="0.02"/></geometry><material name="base"><color rgba="0.3 0.3 0.32 1"/></material></visual>
    <visual><origin xyz="-0.433013 -0.250000 -0.02"/><geometry><cylinder radius="0.04" length="0.02"/></geometry><material name="base"><color rgba="0.3 0.3 0.32 1"/></material></visual>
    <visual><origin xyz="0.433013 -0.250000 -0.02"/><geometry><cylinder radius="0.04" length="0.02"/></geometry><material name="base"><color rgba="0.3 0.3 0.32 1"/></material></visual>
  </link>
  <link name="proximal1"><inertial><origin xyz="0.150000 0 0"/><mass value="1.0"/><inertia ixx="1e-4" ixy="0" ixz="0" iyy="0.00750000" iyz="0" izz="0.00750000"/></inertial><visual><origin xyz="0.150000 0 0" rpy="0 1.5707963267948966 0"/><geometry><cylinder radius="0.018" length="0.3"/></geometry><material name="proximal"><color rgba="0.25 0.35 0.6 1"/></material></visual></link>
  <link name="distal1"><inertial><origin xyz="0.150000 0 0"/><mass value="0.8"/><inertia ixx="1e-4" ixy="0" ixz="0" iyy="0.00600000" iyz="0" izz="0.00600000"/></inertial><visual><origin xyz="0.150000 0 0" rpy="0 1.5707963267948966 0"/><geometry><cylinder radius="0.012" length="0.3"/></geometry><material name="distal"><color rgba="0.8 0.8 0.82 1"/></material></visual></link>
  <link name="proximal2"><inertial><origin xyz="0.150000 0 0"/><mass value="1.0"/><inertia ixx="1e-4" ixy="0" ixz="0" iyy="0.00750000" iyz="0" izz="0.00750000"/></inertial><visual><origin xyz="0.150000 0 0" rpy="0 1.5707963267948966 0"/><geometry><cylinder radius="0.018" length="0.3"/></geometry><material name="proximal"><color rgba="0.25 0.35 0.6 1"/></material></visual></link>
  <link name="distal2"><inertial><origin xyz="0.150000 0 0"/><mass value="0.8"/><inertia ixx="1e-4" ixy="0" ixz="0" iyy="0.00600000" iyz="0" izz="0.00600000"/></inertial><visual><origin xyz="0.150000 0 0" rpy="0 1.5707963267948966 0"/><geometry><cylinder radius="0.012" length="0.3"/></geometry><material name="distal"><color rgba="0.8 0.8 0.82 1"/></material></visual></link>
  <link name="distal2_tip"/>
  <link name="proximal3"><inertial><origin xyz="0.150000 0 0"/><mass value="1.0"/><inertia ixx="1e-4" ixy="0" ixz="0" iyy="0.00750000" iyz="0" izz="0.00750000"/></inertial><visual><origin xyz="0.150000 0 0" rpy="0 1.5707963267948966 0"/><geometry><cylinder radius="0.018" length="0.3"/></geometry><material name="proximal"><color rgba="0.25 0.35 0.6 1"/></material></visual></link>
  <link name="distal3"><inertial><origin xyz="0.150000 0 0"/><mass value="0.8"/><inertia ixx="1e-4" ixy="0" ixz="0" iyy="0.00600000" iyz="0" izz="0.00600000"/></inertial><visual><origin xyz="0.150000 0 0" rpy="0 1.5707963267948966 0"/><geometry><cylinder radius="0.012" length="0.3"/></geometry><material name="distal"><color rgba="0.8 0.8 0.82 1"/></material></visual></link>
  <link name="distal3_tip"/>
  <link name="platform"><inertial><origin xyz="-0.15 0 0"/><mass value="2.0"/><inertia ixx="0.01125000" ixy="0" ixz="0" iyy="0.01125000" iyz="0" izz="0.02250000"/></inertial><visual><origin xyz="-0.15 0 0"/><geometry><cylinder radius="0.16999999999999998" length="0.02"/></geometry><material name="platform"><color rgba="0.85 0.45 0.2 1"/></material></visual></link>
  <link name="platform_joint2"/>
  <link name="platform_joint3"/>
  <joint name="a1" type="revolute"><parent link="world"/><child link="proximal1"/><origin xyz="0.000000000 0.500000000 0"/><axis xyz="0 0 1"/><limit lower="-6.3" upper="6.3" effort="20.0" velocity="20"/></joint>
  <joint name="e1" type="revolute"><parent link="proximal1"/><child link="distal1"/><origin xyz="0.3 0 0"/><axis xyz="0 0 1"/><limit lower="-6.3" upper="6.3" effort="0" velocity="20"/></joint>
  <joint name="p1" type="revolute"><parent link="distal1"/><child link="platform"/><origin xyz="0.3 0 0"/><axis xyz="0 0 1"/><limit lower="-6.3" upper="6.3" effort="0" velocity="20"/></joint>
  <joint name="a2" type="revolute"><parent link="world"/><child link="proximal2"/><origin xyz="-0.433012702 -0.250000000 0"/><axis xyz="0 0 1"/><limit lower="-6.3" upper="6.3" effort="20.0" velocity="20"/></joint>
  <joint name="e2" type="revolute"><parent link="proximal2"/><child link="distal2"/><origin xyz="0.3 0 0"/><axis xyz="0 0 1"/><limit lower="-6.3" upper="6.3" effort="0" velocity="20"/></joint>
  <joint name="distal2_end" type="fixed"><parent link="distal2"/><child link="distal2_tip"/><origin xyz="0.3 0 0"/></joint>
  <joint name="a3" type="revolute"><parent link="world"/><child link="proximal3"/><origin xyz="0.433012702 -0.250000000 0"/><axis xyz="0 0 1"/><limit lower="-6.3" upper="6.3" effort="20.0" velocity="20"/></joint>
  <joint name="e3" type="revolute"><parent link="proximal3"/><child link="distal3"/><origin xyz="0.3 0 0"/><axis xyz="0 0 1"/><limit lower="-6.3" upper="6.3" effort="0" velocity="20"/></joint>
  <joint name="distal3_end" type="fixed"><parent link="distal3"/><child link="distal3_tip"/><origin xyz="0.3 0 0"/></joint>
  <joint name="platform_joint2_mount" type="fixed"><parent link="platform"/><child link="platform_joint2"/><origin xyz="-0.225000000000 0.129903810568 0"/></joint>
  <joint name="platform_joint3_mount" type="fixed"><parent link="platform"/><child link="platform_joint3"/><origin xyz="-0.225000000000 -0.129903810568 0"/></joint>
  <link name="platform_centre"/>
  <joint name="platform_centre_mount" type="fixed"><parent link="platform"/><child link="platform_centre"/><origin xyz="-0.15 0 0" rpy="0 0 -1.570796326794897"/></joint>
  <pmsing version="1">
    <task frame="platform_centre" type="se2"/>
    <gravity xyz="0 0 -9.81"/>
    <closure name="platform_joint2" type="point" link_a="platform_joint2" link_b="distal2_tip"/>
    <closure name="platform_joint3" type="point" link_a="platform_joint3" link_b="distal3_tip"/>
    <actuator joint="a1" min="-20.0" max="20.0"/>
    <actuator joint="a2" min="-20.0" max="20.0"/>
    <actuator joint="a3" min="-20.0" max="20.0"/>
    <home x="0.0 0.0 0.3">
      <seed joint="a1" position="-2.622889584"/>
      <seed joint="e1" position="1.856908776"/>
      <seed joint="p1" position="2.636777134"/>
      <seed joint="a2" position="-0.528494481"/>
      <seed joint="e2" position="1.856908776"/>
      <seed joint="a3" position="1.565900621"/>
      <seed joint="e3" position="-4.426276531"/>
    </home>
  </pmsing>
</robot>
