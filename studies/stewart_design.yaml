# Which Stewart-platform geometries carry 0-5 kg (masses ±10 %) through their singular pose within
# 2 mm, and how fast? Base radius × platform radius (5 × 4 designs of pmsing's parametric 6-UPS
# platform, pmsing/model/generators/stewart.py), each on the path library's paths (the platform
# rotating by 80° about the vertical through the 90° Fichter pose), each a robust verdict and plan.
# Run: pmsing sweep studies/stewart_design.yaml --out stewart.parquet; pmsing plot-study stewart.parquet --out map.png
name: stewart_design
robot:
  generator: stewart
  base_radius: {linspace: [0.40, 0.60, 5]}
  platform_radius: {linspace: [0.22, 0.34, 4]}
compute: robust
uncertainty: stewart_payload_set.yaml
tolerance: 0.002
grid_points: 400
paths:
  family: file
  files: [stewart_library/rotation_through_singularity.yaml]
