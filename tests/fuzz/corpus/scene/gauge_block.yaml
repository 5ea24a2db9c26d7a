%YAML:1.0
---
# Calibration: a gauge block of known height (25.000 mm) on the reference plane.
include: rig.yaml
name: gauge_block
objects:
  - { type: plane, name: reference, z: 0, albedo: 0.85 }
  - { type: box, name: gauge, center: [0, 66], size: [35, 50, 25.0], albedo: 0.8 }
