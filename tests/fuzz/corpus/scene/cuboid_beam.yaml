%YAML:1.0
---
# Experiment 1 (thesis): a cuboid and a triangular beam on the reference plane.
include: rig.yaml
name: cuboid_beam
objects:
  - { type: plane, name: reference, z: 0, albedo: 0.85 }
  - { type: box, name: cuboid, center: [-45, 66], size: [50, 70, 30], yaw: 0, albedo: 0.8 }
  - { type: wedge, name: beam, center: [40, 66], width: 50, height: 25, length: 110, apex_offset: 0, yaw: 0, albedo: 0.8 }
