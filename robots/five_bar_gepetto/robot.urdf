<?xml version="1.0"?>
<!--
  The five-bar of robots/five_bar.urdf in the layout of Gepetto's example-parallel-robots: this
  URDF tree (no <pmsing> block; the loop frames closedloop3D_A/B are links) and robot.yaml beside it.
  Gravity is the collection's default, -9.81 m/s^2 along z (perpendicular to the plane here).

  A planar five-bar (RRRRR): two actuated base revolutes 0.2 m apart, proximal links 0.25 m, distal
  links 0.3 m, a 0.5 kg payload at the end effector, in the vertical x-y plane (gravity -y). Working
  mode: both elbows outward. The same machine is written as MJCF in five_bar.xml.

  Type-II (force) singularity: the two distal links collinear. On the line x = 0.1 m it is the pose
  x = (0.1, 0.15): elbows at (-0.2, 0.15) and (0.4, 0.15) (3-4-5 triangles), sigma_min(J) = 0.
  Path through it: robots/paths/five_bar_through_singularity.yaml.

  Joint zeros are the home pose x = (0.1, 0.3) (the origins' rpy), so joint coordinates are offsets
  from home, as MJCF's qpos0 is.
-->
<robot name="five_bar">
  <link name="world">
    <visual>
      <origin xyz="0.1 -0.02 0"/>
      <geometry><box size="0.34 0.04 0.03"/></geometry>
      <material name="base"><color rgba="0.3 0.3 0.32 1"/></material>
    </visual>
  </link>
  <link name="proximal1">
    <inertial><origin xyz="0.125 0 0"/><mass value="0.6"/>
      <inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.003125" iyz="0" izz="0.003125"/></inertial>
    <visual><origin xyz="0.125 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.018" length="0.25"/></geometry>
      <material name="proximal"><color rgba="0.25 0.35 0.6 1"/></material></visual>
  </link>
  <link name="distal1">
    <inertial><origin xyz="0.15 0 0"/><mass value="0.4"/>
      <inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.003" iyz="0" izz="0.003"/></inertial>
    <visual><origin xyz="0.15 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.012" length="0.3"/></geometry>
      <material name="distal"><color rgba="0.8 0.8 0.82 1"/></material></visual>
  </link>
  <link name="ee">
    <inertial><origin xyz="0 0 0"/><mass value="0.5"/>
      <inertia ixx="1e-05" ixy="0" ixz="0" iyy="1e-05" iyz="0" izz="1e-05"/></inertial>
    <visual><geometry><sphere radius="0.025"/></geometry>
      <material name="payload"><color rgba="0.85 0.3 0.2 1"/></material></visual>
  </link>
  <link name="proximal2">
    <inertial><origin xyz="0.125 0 0"/><mass value="0.6"/>
      <inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.003125" iyz="0" izz="0.003125"/></inertial>
    <visual><origin xyz="0.125 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.018" length="0.25"/></geometry>
      <material name="proximal"><color rgba="0.25 0.35 0.6 1"/></material></visual>
  </link>
  <link name="distal2">
    <inertial><origin xyz="0.15 0 0"/><mass value="0.4"/>
      <inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.003" iyz="0" izz="0.003"/></inertial>
    <visual><origin xyz="0.15 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.012" length="0.3"/></geometry>
      <material name="distal"><color rgba="0.8 0.8 0.82 1"/></material></visual>
  </link>
  <link name="distal2_tip"/>
  <link name="closedloop3D_A"/>
  <link name="closedloop3D_B"/>

  <joint name="a1" type="revolute">
    <parent link="world"/><child link="proximal1"/>
    <origin xyz="0 0 0" rpy="0 0 2.343501455255869"/><axis xyz="0 0 1"/>
    <limit lower="-3.1" upper="3.1" effort="15" velocity="20"/>
  </joint>
  <joint name="p1" type="revolute">
    <parent link="proximal1"/><child link="distal1"/>
    <origin xyz="0.25 0 0" rpy="0 0 -1.9283674304404068"/><axis xyz="0 0 1"/>
    <limit lower="-3.1" upper="3.1" effort="0" velocity="20"/>
  </joint>
  <joint name="ee_mount" type="fixed">
    <parent link="distal1"/><child link="ee"/><origin xyz="0.3 0 0"/>
  </joint>
  <joint name="a2" type="revolute">
    <parent link="world"/><child link="proximal2"/>
    <origin xyz="0.2 0 0" rpy="0 0 0.7980911983339246"/><axis xyz="0 0 1"/>
    <limit lower="-3.1" upper="3.1" effort="15" velocity="20"/>
  </joint>
  <joint name="p2" type="revolute">
    <parent link="proximal2"/><child link="distal2"/>
    <origin xyz="0.25 0 0" rpy="0 0 1.9283674304404066"/><axis xyz="0 0 1"/>
    <limit lower="-3.1" upper="3.1" effort="0" velocity="20"/>
  </joint>
  <joint name="loop_A" type="fixed">
    <parent link="ee"/><child link="closedloop3D_A"/><origin xyz="0 0 0"/>
  </joint>
  <joint name="loop_B" type="fixed">
    <parent link="distal2_tip"/><child link="closedloop3D_B"/><origin xyz="0 0 0"/>
  </joint>
  <joint name="distal2_end" type="fixed">
    <parent link="distal2"/><child link="distal2_tip"/><origin xyz="0.3 0 0"/>
  </joint>

</robot>
