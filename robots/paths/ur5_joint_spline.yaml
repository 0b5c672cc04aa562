# UR5 (example-robot-data, open chain: task = joint space): a joint-space spline (rad).
type: spline
knots: [0, 1, 2, 3]
waypoints:
  - [0.0, -1.2, 1.0, -0.8, 0.4, 0.0]
  - [0.6, -1.0, 1.4, -1.0, 0.6, 0.5]
  - [1.2, -1.4, 1.1, -0.6, 0.2, 1.0]
  - [1.8, -1.1, 0.8, -0.9, 0.5, 1.5]
