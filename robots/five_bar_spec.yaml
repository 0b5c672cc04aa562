# The five-bar of robots/five_bar.urdf as a robot spec: the plain URDF tree of the Gepetto layout
# (robots/five_bar_gepetto/robot.urdf, which has no <pmsing> block) plus pmsing's declarations.
model: five_bar_gepetto/robot.urdf
task: ee:x,y
closures:
  - {name: ee_joint, type: point, link_a: ee, link_b: distal2_tip}
actuators:
  - {joint: a1, min: -15, max: 15}
  - {joint: a2, min: -15, max: 15}
gravity: [0, -9.81, 0]
home: {x: [0.1, 0.3]}
