%YAML:1.0
---
# A tall step (80 mm) whose +x face turns away from the projector: the plane
# beyond it, x = 70..80.8 mm, lies in the projector's shadow, and the camera
# (at x = 200) sees that shadow.
include: rig.yaml
name: step
objects:
  - { type: plane, name: reference, z: 0, albedo: 0.85 }
  - { type: steps, name: step, origin: [-10, 66], width: 150, run: 80, heights: [80], albedo: 0.8 }
