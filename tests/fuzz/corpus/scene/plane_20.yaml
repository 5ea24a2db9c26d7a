%YAML:1.0
---
# Calibration: a flat plate covering the whole view at 20 mm above the reference plane.
include: rig.yaml
name: plane_20
objects:
  - { type: plane, name: plate, z: 20, albedo: 0.85 }
