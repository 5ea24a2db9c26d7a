%YAML:1.0
---
# A plane tilted by 35 degrees about the fringes' direction (world y), rising
# towards -x (facing the camera), that fills the camera's view: 20 mm above
# the reference at the middle of the view, about -45 .. 70 mm across it. Its
# fringes are wider than the reference plane's by the ratio of the cosines of
# the camera's and the projector's incidence angles, about 15 % in the middle
# of the view: a genuine frame the frame-level checks must keep.
include: rig.yaml
name: tilted_plane
objects:
  - { type: plane, name: tilted, point: [8, 66, 20], normal: [0.573576, 0, 0.819152], albedo: 0.85 }
