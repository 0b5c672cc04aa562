# The thesis's Example 17 as a set: masses +0..15 %, joint damping up to 3 N·m·s/rad (revolute, point
# closures included) and 6 N·s/m (prismatic). Its vertices include Example 17's plant.
mass_scale: [1.0, 1.15]
damping:
  revolute: [0.0, 3.0]
  prismatic: [0.0, 6.0]
