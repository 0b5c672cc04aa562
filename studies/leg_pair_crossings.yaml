# Which straight crossings of the leg pair's singular line y = 0 are trackable, and how fast?
# 40 crossing points × 50 angles = 2000 lines of 0.15 m through (x, 0), each verified and, where
# trackable, planned time-optimally. Run: pmsing sweep studies/leg_pair_crossings.yaml --out legs.parquet
name: leg_pair_crossings
robot: ../robots/planar_2rpr.urdf
compute: plan
grid_points: 300
paths:
  family: line
  point_x: {linspace: [0.42, 0.58, 40]}
  point_y: 0.0
  angle_deg: {linspace: [20, 160, 50]}
  length: 0.15
