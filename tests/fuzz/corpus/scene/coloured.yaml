%YAML:1.0
---
# Coloured objects: red, green, blue and dark blocks (20 mm) on the white plane.
include: rig.yaml
name: coloured
objects:
  - { type: plane, name: reference, z: 0, albedo: 0.85 }
  - { type: box, name: red,   center: [-45, 30],  size: [60, 45, 20], albedo: [0.80, 0.10, 0.08] }
  - { type: box, name: green, center: [45, 30],   size: [60, 45, 20], albedo: [0.10, 0.70, 0.12] }
  - { type: box, name: blue,  center: [-45, 102], size: [60, 45, 20], albedo: [0.08, 0.12, 0.75] }
  - { type: box, name: dark,  center: [45, 102],  size: [60, 45, 20], albedo: 0.12 }
