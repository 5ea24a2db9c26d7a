%YAML:1.0
---
# Calibration: the bare reference plane.
include: rig.yaml
name: plane_0
objects:
  - { type: plane, name: reference, z: 0, albedo: 0.85 }
