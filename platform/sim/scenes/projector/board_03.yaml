%YAML:1.0
---
# Projector calibration view: the pose camera/board_03.yaml first had, the grey
# chessboard (dark squares at half the white's reflectance, so the pattern's
# colour sequence stays readable across them) and the room light off (the
# rig's ambient): the projector lights it, white for the corners, the
# pattern for their phase.
include: ../camera/board_room.yaml
name: projector_board_03
radiometry:
  ambient: 0.02
objects:
  - { type: plate, name: board, center: [55.8, 83.1, 50.0], tilt: [0, 30, -15], size: [96, 72], thickness: 3, albedo: 0.85, texture: ../textures/chessboard_9x6_8mm_grey.png }
