%YAML:1.0
---
# Calibration: a flat plate covering the whole view at 10 mm above the reference plane.
include: rig.yaml
name: plane_10
objects:
  - { type: plane, name: plate, z: 10, albedo: 0.85 }
