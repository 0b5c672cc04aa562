# How often does the leg pair track its robust plans over plants drawn from Example 16's set (masses
# +0..10 %, damping up to 1 N·m·s/rad and 3 N·s/m)? Per thesis path 2, 3 and 5: the robust plan within
# 2 mm (as `pmsing plan --uncertainty`), then the modified controller on the full plant at every vertex
# and at 50 random members (as `pmsing simulate --uncertainty --members vertices+50`): 3 × 58 = 174
# closed-loop runs. Run: pmsing sweep studies/leg_pair_tracking.yaml --out tracking.parquet
name: leg_pair_tracking
robot: ../robots/planar_2rpr.urdf
compute: simulate
uncertainty: example16_set.yaml
tolerance: 0.002
trajectory: robust
controller: modified
members: vertices+50
seed: 1
grid_points: 1000
paths:
  family: file
  files: [thesis:2, thesis:3, thesis:5]
