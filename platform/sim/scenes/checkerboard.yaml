%YAML:1.0
---
# A printed checkerboard (paper 0.1 mm thick, 15 mm squares, black 0.06 and white 0.85)
# on the plane: albedo edges every few fringes, no depth edges.
include: rig.yaml
name: checkerboard
objects:
  - { type: plane, name: reference, z: 0, albedo: 0.85 }
  - { type: box, name: black, center: [-67.5, 13.5], size: [15, 15, 0.1], albedo: 0.06 }
  - { type: box, name: black, center: [-67.5, 43.5], size: [15, 15, 0.1], albedo: 0.06 }
  - { type: box, name: black, center: [-67.5, 73.5], size: [15, 15, 0.1], albedo: 0.06 }
  - { type: box, name: black, center: [-67.5, 103.5], size: [15, 15, 0.1], albedo: 0.06 }
  - { type: box, name: black, center: [-52.5, 28.5], size: [15, 15, 0.1], albedo: 0.06 }
  - { type: box, name: black, center: [-52.5, 58.5], size: [15, 15, 0.1], albedo: 0.06 }
  - { type: box, name: black, center: [-52.5, 88.5], size: [15, 15, 0.1], albedo: 0.06 }
  - { type: box, name: black, center: [-52.5, 118.5], size: [15, 15, 0.1], albedo: 0.06 }
  - { type: box, name: black, center: [-37.5, 13.5], size: [15, 15, 0.1], albedo: 0.06 }
  - { type: box, name: black, center: [-37.5, 43.5], size: [15, 15, 0.1], albedo: 0.06 }
  - { type: box, name: black, center: [-37.5, 73.5], size: [15, 15, 0.1], albedo: 0.06 }
  - { type: box, name: black, center: [-37.5, 103.5], size: [15, 15, 0.1], albedo: 0.06 }
  - { type: box, name: black, center: [-22.5, 28.5], size: [15, 15, 0.1], albedo: 0.06 }
  - { type: box, name: black, center: [-22.5, 58.5], size: [15, 15, 0.1], albedo: 0.06 }
  - { type: box, name: black, center: [-22.5, 88.5], size: [15, 15, 0.1], albedo: 0.06 }
  - { type: box, name: black, center: [-22.5, 118.5], size: [15, 15, 0.1], albedo: 0.06 }
  - { type: box, name: black, center: [-7.5, 13.5], size: [15, 15, 0.1], albedo: 0.06 }
  - { type: box, name: black, center: [-7.5, 43.5], size: [15, 15, 0.1], albedo: 0.06 }
  - { type: box, name: black, center: [-7.5, 73.5], size: [15, 15, 0.1], albedo: 0.06 }
  - { type: box, name: black, center: [-7.5, 103.5], size: [15, 15, 0.1], albedo: 0.06 }
  - { type: box, name: black, center: [7.5, 28.5], size: [15, 15, 0.1], albedo: 0.06 }
  - { type: box, name: black, center: [7.5, 58.5], size: [15, 15, 0.1], albedo: 0.06 }
  - { type: box, name: black, center: [7.5, 88.5], size: [15, 15, 0.1], albedo: 0.06 }
  - { type: box, name: black, center: [7.5, 118.5], size: [15, 15, 0.1], albedo: 0.06 }
  - { type: box, name: black, center: [22.5, 13.5], size: [15, 15, 0.1], albedo: 0.06 }
  - { type: box, name: black, center: [22.5, 43.5], size: [15, 15, 0.1], albedo: 0.06 }
  - { type: box, name: black, center: [22.5, 73.5], size: [15, 15, 0.1], albedo: 0.06 }
  - { type: box, name: black, center: [22.5, 103.5], size: [15, 15, 0.1], albedo: 0.06 }
  - { type: box, name: black, center: [37.5, 28.5], size: [15, 15, 0.1], albedo: 0.06 }
  - { type: box, name: black, center: [37.5, 58.5], size: [15, 15, 0.1], albedo: 0.06 }
  - { type: box, name: black, center: [37.5, 88.5], size: [15, 15, 0.1], albedo: 0.06 }
  - { type: box, name: black, center: [37.5, 118.5], size: [15, 15, 0.1], albedo: 0.06 }
  - { type: box, name: black, center: [52.5, 13.5], size: [15, 15, 0.1], albedo: 0.06 }
  - { type: box, name: black, center: [52.5, 43.5], size: [15, 15, 0.1], albedo: 0.06 }
  - { type: box, name: black, center: [52.5, 73.5], size: [15, 15, 0.1], albedo: 0.06 }
  - { type: box, name: black, center: [52.5, 103.5], size: [15, 15, 0.1], albedo: 0.06 }
  - { type: box, name: black, center: [67.5, 28.5], size: [15, 15, 0.1], albedo: 0.06 }
  - { type: box, name: black, center: [67.5, 58.5], size: [15, 15, 0.1], albedo: 0.06 }
  - { type: box, name: black, center: [67.5, 88.5], size: [15, 15, 0.1], albedo: 0.06 }
  - { type: box, name: black, center: [67.5, 118.5], size: [15, 15, 0.1], albedo: 0.06 }
