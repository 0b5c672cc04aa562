<?xml version="1.0"?>
<!--
  The thesis's two-DOF planar parallel manipulator (Fig. 1.2, 2.1): two legs, each a passive revolute
  joint at the base, a lower link, an active prismatic joint, an upper link and a passive revolute joint
  at the end effector, which carries a 7 kg point mass. Planar motion in the world x-y plane.

  Tree: leg 1 carries the end effector (fixed joint at its tip); leg 2 ends at its tip, which the
  3D loop closure pins to the end effector's origin. A point closure lets the two bodies rotate freely
  about each other, so it stands for the passive revolute joints at the end effector; the end effector
  is a point mass, so attaching it rigidly to leg 1's tip does not change the inertial dynamics. Joint
  friction does see both end-effector joints: one per leg, in series through the end effector, whose
  rotational inertia is neglected, so a damping d per joint acts as d/2 on the relative rotation of the
  two legs (joints_in_series="2").

  Joint coordinates: the prismatic joint's position is the leg length (base joint to end effector, m).
  The base joints' zero angle points the leg along world +y; positive angles turn it counter-clockwise.

  Centre-of-mass reading (A) of Fig. 2.1: lower-link COM 0.15 m from the base joint, with I_a = 0.051
  kg m^2 about that COM; upper-link COM 0.15 m from the end-effector joint, with I_b = 0.031 kg m^2
  about its COM. It reproduces the printed M within 1 % and the path-5 switching point (pi, 23.61).
-->
<robot name="planar_2rpr">
  <link name="world">
    <!-- The base pivots at (0, 0) and (1, 0) (visual only). -->
    <visual>
      <origin xyz="0 0 0"/>
      <geometry><cylinder radius="0.05" length="0.03"/></geometry>
      <material name="base"><color rgba="0.3 0.3 0.32 1"/></material>
    </visual>
    <visual>
      <origin xyz="1 0 0"/>
      <geometry><cylinder radius="0.05" length="0.03"/></geometry>
      <material name="base"><color rgba="0.3 0.3 0.32 1"/></material>
    </visual>
  </link>

  <!-- Leg 1, base joint at (0, 0) -->
  <link name="leg1_lower">
    <inertial>
      <origin xyz="0.15 0 0"/>
      <mass value="5.0"/>
      <inertia ixx="0.0005" ixy="0" ixz="0" iyy="0.051" iyz="0" izz="0.051"/>
    </inertial>
    <visual>
      <origin xyz="0.175 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.03" length="0.35"/></geometry>
      <material name="housing"><color rgba="0.25 0.35 0.6 1"/></material>
    </visual>
  </link>
  <link name="leg1_upper">
    <inertial>
      <origin xyz="-0.15 0 0"/>
      <mass value="3.0"/>
      <inertia ixx="0.0002" ixy="0" ixz="0" iyy="0.031" iyz="0" izz="0.031"/>
    </inertial>
    <visual>
      <origin xyz="-0.175 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.018" length="0.35"/></geometry>
      <material name="rod"><color rgba="0.8 0.8 0.82 1"/></material>
    </visual>
  </link>
  <link name="end_effector">
    <inertial>
      <origin xyz="0 0 0"/>
      <mass value="7.0"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>
    </inertial>
    <visual>
      <geometry><sphere radius="0.045"/></geometry>
      <material name="payload"><color rgba="0.85 0.3 0.2 1"/></material>
    </visual>
  </link>
  <joint name="leg1_base" type="revolute">
    <parent link="world"/>
    <child link="leg1_lower"/>
    <origin xyz="0 0 0" rpy="0 0 1.5707963267948966"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.0" upper="3.0" effort="0" velocity="20"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <joint name="leg1_slide" type="prismatic">
    <parent link="leg1_lower"/>
    <child link="leg1_upper"/>
    <origin xyz="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="0.35" upper="0.7" effort="2100" velocity="5"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <joint name="leg1_tip" type="fixed">
    <parent link="leg1_upper"/>
    <child link="end_effector"/>
    <origin xyz="0 0 0"/>
  </joint>

  <!-- Leg 2, base joint at (1, 0) -->
  <link name="leg2_lower">
    <inertial>
      <origin xyz="0.15 0 0"/>
      <mass value="5.0"/>
      <inertia ixx="0.0005" ixy="0" ixz="0" iyy="0.051" iyz="0" izz="0.051"/>
    </inertial>
    <visual>
      <origin xyz="0.175 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.03" length="0.35"/></geometry>
      <material name="housing"/>
    </visual>
  </link>
  <link name="leg2_upper">
    <inertial>
      <origin xyz="-0.15 0 0"/>
      <mass value="3.0"/>
      <inertia ixx="0.0002" ixy="0" ixz="0" iyy="0.031" iyz="0" izz="0.031"/>
    </inertial>
    <visual>
      <origin xyz="-0.175 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.018" length="0.35"/></geometry>
      <material name="rod"/>
    </visual>
  </link>
  <joint name="leg2_base" type="revolute">
    <parent link="world"/>
    <child link="leg2_lower"/>
    <origin xyz="1 0 0" rpy="0 0 1.5707963267948966"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.0" upper="3.0" effort="0" velocity="20"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <joint name="leg2_slide" type="prismatic">
    <parent link="leg2_lower"/>
    <child link="leg2_upper"/>
    <origin xyz="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="0.35" upper="0.7" effort="2100" velocity="5"/>
    <dynamics damping="0" friction="0"/>
  </joint>

  <!-- Closed-chain declarations; standard URDF parsers ignore this element. -->
  <pmsing version="1">
    <task frame="end_effector" type="translation" axes="x y"/>
    <gravity xyz="2 -8 0"/>
    <closure name="end_effector_joint" type="point" link_a="end_effector" link_b="leg2_upper"
             damping="0" joints_in_series="2"/>
    <actuator joint="leg1_slide" min="-1800" max="2100"/>
    <actuator joint="leg2_slide" min="-1800" max="2100"/>
    <home x="0.5 0.25">
      <seed joint="leg1_base" position="-1.1071487"/>
      <seed joint="leg1_slide" position="0.5590170"/>
      <seed joint="leg2_base" position="1.1071487"/>
      <seed joint="leg2_slide" position="0.5590170"/>
    </home>
  </pmsing>
</robot>
