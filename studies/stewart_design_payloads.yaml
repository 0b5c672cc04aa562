# How much payload can each Stewart-platform design carry through its singular pose within 2 mm
# (masses ±10 %)? Platform mass × the legs' largest force (3 × 3 designs of pmsing's parametric 6-UPS
# platform, pmsing/model/generators/stewart.py) × payloads 20-80 kg, each a robust verdict and plan on
# the path library. plot-study colours each design by its payload limit on this axis (the largest
# payload up to which every path is robustly trackable).
# Run: pmsing sweep studies/stewart_design_payloads.yaml --out payloads.parquet
name: stewart_design_payloads
robot:
  generator: stewart
  platform_mass: [15.0, 25.0, 35.0]
  force_max: [3000.0, 4000.0, 5000.0]
compute: robust
uncertainty: stewart_payload_set.yaml
tolerance: 0.002
grid_points: 400
payloads: [20.0, 30.0, 40.0, 50.0, 60.0, 70.0, 80.0]
paths:
  family: file
  files: [stewart_library/rotation_through_singularity.yaml]
