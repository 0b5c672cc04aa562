# How much payload can the leg pair carry through its singularities on the thesis's paths 2, 3 and 5,
# for every plant of Example 16's set (masses +0..10 %, damping up to 1 N·m·s/rad and 3 N·s/m), within
# 2 mm? 3 paths × 6 payloads = 18 robust verdicts (each a robust plan; about 10-20 s each).
# Run: pmsing sweep studies/leg_pair_payloads.yaml --out payloads.parquet
name: leg_pair_payloads
robot: ../robots/planar_2rpr.urdf
compute: robust
uncertainty: example16_set.yaml
tolerance: 0.002
grid_points: 600
payloads: [0.0, 0.5, 1.0, 1.5, 2.0, 3.0]
paths:
  family: file
  files: [thesis:2, thesis:3, thesis:5]
