# The reliability benchmark as a study: 10 000 random cubic splines through 4 points in and around
# the leg pair's workspace (many cross its singular line y = 0), each verified by both verdicts —
# the 13-step procedure and reachability — with the grid refined while they disagree. The results'
# verdicts_agree column must be true on every row that is not an error (paths leaving the workspace).
# Run: pmsing sweep studies/verdict_agreement.yaml --out agreement.parquet
name: verdict_agreement
robot: ../robots/planar_2rpr.urdf
compute: verify
grid_points: 300
seed: 2026
paths:
  family: spline
  count: 10000
  waypoints: 4
  low: [0.4, -0.15]
  high: [0.6, 0.2]
