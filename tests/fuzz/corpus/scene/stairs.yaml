%YAML:1.0
---
# A staircase of three 15 mm steps rising along +x, and a small mesh pyramid.
include: rig.yaml
name: stairs
objects:
  - { type: plane, name: reference, z: 0, albedo: 0.85 }
  - { type: steps, name: stairs, origin: [-90, 66], width: 120, run: 35, heights: [15, 30, 45], albedo: 0.8 }
  - { type: mesh, name: pyramid, file: meshes/pyramid.obj, scale: 1, translate: [60, 66, 0], albedo: 0.8 }
