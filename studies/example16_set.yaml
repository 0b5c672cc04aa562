# The thesis's Example 16 as a set: masses +0..10 %, damping up to 1 N·m·s/rad and 3 N·s/m.
mass_scale: [1.0, 1.10]
damping:
  revolute: [0.0, 1.0]
  prismatic: [0.0, 3.0]
