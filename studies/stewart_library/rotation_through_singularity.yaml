# Stewart platform: rotation about the vertical from 50° to 130° at home height, through the
# Type-II singular pose at 90° (robots/README: Fichter's singularity), with a small sway in x.
type: se3
knots: [0, 1, 2, 3, 4]
positions:
  - [0.0, 0.0, 0.7]
  - [0.01, 0.0, 0.7]
  - [0.0, 0.0, 0.7]
  - [-0.01, 0.0, 0.7]
  - [0.0, 0.0, 0.7]
orientations:
  - [0.0, 0.0, 0.422618261741, 0.906307787037]
  - [0.0, 0.0, 0.573576436351, 0.819152044289]
  - [0.0, 0.0, 0.707106781187, 0.707106781187]
  - [0.0, 0.0, 0.819152044289, 0.573576436351]
  - [0.0, 0.0, 0.906307787037, 0.422618261741]
