# Thesis path 5 as a path file: C1, with r'' jumps at s = 0 and s = pi.
type: expressions
pieces:
  - s: [-2, 0]
    x: ["0.56 + 0.075*s", "-0.075 - 0.04*s^2"]
  - s: [0, pi]
    x: ["0.56 + 0.075*cos(s - pi/2)", "0.075*sin(s - pi/2)"]
  - s: [pi, 5]
    x: ["0.56 - 0.075*(s - pi)", "0.075 + 0.04*(s - pi)^2"]
