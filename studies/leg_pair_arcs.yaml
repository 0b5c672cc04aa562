# Which circular arcs through the leg pair's singular line can it track, and how fast? Arcs of 0.15 m
# whose midpoint is (0.5, 0) on y = 0, at 29 crossing angles × 13 signed curvatures (0: the straight
# line), each verified and, where trackable, planned time-optimally.
# Run: pmsing sweep studies/leg_pair_arcs.yaml --out arcs.parquet; pmsing plot-study arcs.parquet --out arcs.png
name: leg_pair_arcs
robot: ../robots/planar_2rpr.urdf
compute: plan
grid_points: 300
paths:
  family: arc
  point_x: 0.5
  point_y: 0.0
  angle_deg: {linspace: [20, 160, 29]}
  length: 0.15
  curvature: {linspace: [-12, 12, 13]}
