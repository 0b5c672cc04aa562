# A 2-DOF path that stays well above the singular line y = 0 (no force singularity on it).
type: expressions
pieces:
  - s: [0, 4]
    x: ["0.5 + 0.06*cos(s)", "0.2 + 0.04*sin(s)"]
