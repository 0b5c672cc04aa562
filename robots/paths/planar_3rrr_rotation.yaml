# Planar 3-RRR (robots/planar_3rrr.urdf, se2 task x, y, θ): the platform turns about its centre at
# the origin from θ = 0.30 to 1.00 rad, through the Type-II singular pose θ* = 0.634184 rad (every
# distal link radial, their lines meeting at the centre) at s = 0.477406.
type: expressions
pieces:
  - s: [0, 1]
    x: ["0", "0", "0.30 + 0.70*s"]
