# Delta robot (robots/delta.urdf): straight up the vertical line x = 0.05 m, y = 0 from z = -0.40 to
# -0.10 m, through the Type-II singular pose z = -0.1546966608 m (s = 0.81768), where the three forearm
# directions become coplanar (det J = 0; the closures stay regular there, unlike at the centre).
type: expressions
pieces:
  - s: [0, 1]
    x: ["0.05", "0", "-0.40 + 0.30*s"]
