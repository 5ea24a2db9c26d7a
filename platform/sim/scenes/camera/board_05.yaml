%YAML:1.0
---
# Camera calibration view 5 of 15: the 9 x 6 chessboard (8 mm squares) held
# in view at a tilt, lit by the room (the projector dark).
include: board_room.yaml
name: board_05
objects:
  - { type: plate, name: board, center: [67.9, 28.3, 50.0], tilt: [-30, 0, -10], size: [96, 72], thickness: 3, albedo: 0.85, texture: ../textures/chessboard_9x6_8mm.png }
