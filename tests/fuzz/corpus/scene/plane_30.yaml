%YAML:1.0
---
# Calibration: a flat plate covering the whole view at 30 mm above the reference plane.
include: rig.yaml
name: plane_30
objects:
  - { type: plane, name: plate, z: 30, albedo: 0.85 }
