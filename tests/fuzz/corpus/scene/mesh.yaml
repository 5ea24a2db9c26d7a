%YAML:1.0
---
include: rig.yaml
objects:
  - { type: mesh, file: meshes/pyramid.obj, scale: 1, translate: [0, 66, 0] }
