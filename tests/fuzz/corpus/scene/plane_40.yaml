%YAML:1.0
---
# Calibration: a flat plate covering the whole view at 40 mm above the reference plane.
include: rig.yaml
name: plane_40
objects:
  - { type: plane, name: plate, z: 40, albedo: 0.85 }
