%YAML:1.0
---
# A sphere of radius 40 mm resting on the reference plane.
include: rig.yaml
name: sphere
objects:
  - { type: plane, name: reference, z: 0, albedo: 0.85 }
  - { type: sphere, name: ball, center: [0, 66, 40], radius: 40, albedo: 0.8 }
