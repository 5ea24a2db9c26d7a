%YAML:1.0
---
# The plane-pose view: the 3 mm chessboard lying flat on the reference plane
# (its top face, where the corners are, at z = 3 mm), turned a little.
include: board_room.yaml
name: board_plane
objects:
  - { type: plate, name: board, center: [12, 64, 3], tilt: [0, 0, 4], size: [96, 72], thickness: 3, albedo: 0.85, texture: ../textures/chessboard_9x6_8mm.png }
