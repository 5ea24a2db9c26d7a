%YAML:1.0
---
# The camera-calibration set-up every board view includes: the rig, the
# projector dark and the room light (ambient 1.0: full white on albedo 0.85
# gives ~170 DN), a grey table at z = 0 under the board.
include: ../rig.yaml
radiometry:
  ambient: 1.0
objects:
  - { type: plane, name: table, z: 0, albedo: 0.3 }
