<!--
  The planar five-bar of five_bar.urdf in MJCF: the same links, masses and limits; the loop closed by a
  connect equality at the distal links' tips; the reference configuration qpos0 is the home pose
  x = (0.1, 0.3). pmsing needs the task frame on the command line: (pmsing verify five_bar.xml
  - -task ee:x,y ...). Contacts are off (contype/conaffinity 0): the links pass each other in the plane.
-->
<mujoco model="five_bar">
  <compiler angle="radian"/>
  <option gravity="0 -9.81 0" timestep="0.0002" integrator="RK4"/>
  <default>
    <geom contype="0" conaffinity="0"/>
    <joint type="hinge" axis="0 0 1" limited="true" range="-3.1 3.1"/>
    <motor ctrlrange="-15 15" ctrllimited="true"/>
  </default>
  <worldbody>
    <geom type="box" pos="0.1 -0.02 0" size="0.17 0.02 0.015" rgba="0.3 0.3 0.32 1"/>
    <body name="proximal1" euler="0 0 2.343501455255869">
      <joint name="a1"/>
      <inertial pos="0.125 0 0" mass="0.6" diaginertia="0.0001 0.003125 0.003125"/>
      <geom type="capsule" fromto="0 0 0 0.25 0 0" size="0.018" rgba="0.25 0.35 0.6 1"/>
      <body name="distal1" pos="0.25 0 0" euler="0 0 -1.9283674304404068">
        <joint name="p1"/>
        <inertial pos="0.15 0 0" mass="0.4" diaginertia="0.0001 0.003 0.003"/>
        <geom type="capsule" fromto="0 0 0 0.3 0 0" size="0.012" rgba="0.8 0.8 0.82 1"/>
        <body name="ee" pos="0.3 0 0">
          <inertial pos="0 0 0" mass="0.5" diaginertia="1e-05 1e-05 1e-05"/>
          <geom type="sphere" size="0.025" rgba="0.85 0.3 0.2 1"/>
        </body>
      </body>
    </body>
    <body name="proximal2" pos="0.2 0 0" euler="0 0 0.7980911983339246">
      <joint name="a2"/>
      <inertial pos="0.125 0 0" mass="0.6" diaginertia="0.0001 0.003125 0.003125"/>
      <geom type="capsule" fromto="0 0 0 0.25 0 0" size="0.018" rgba="0.25 0.35 0.6 1"/>
      <body name="distal2" pos="0.25 0 0" euler="0 0 1.9283674304404066">
        <joint name="p2"/>
        <inertial pos="0.15 0 0" mass="0.4" diaginertia="0.0001 0.003 0.003"/>
        <geom type="capsule" fromto="0 0 0 0.3 0 0" size="0.012" rgba="0.8 0.8 0.82 1"/>
      </body>
    </body>
  </worldbody>
  <equality>
    <connect name="ee_joint" body1="ee" body2="distal2" anchor="0 0 0"/>
  </equality>
  <actuator>
    <motor name="m1" joint="a1" gear="1"/>
    <motor name="m2" joint="a2" gear="1"/>
  </actuator>
</mujoco>
