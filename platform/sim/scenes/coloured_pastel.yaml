%YAML:1.0
---
# Saturated and pastel coloured blocks (20 mm) on the white plane: red, green, blue,
# yellow, cyan, magenta at full saturation and pale pink, mint and sky blue.
include: rig.yaml
name: coloured_pastel
objects:
  - { type: plane, name: reference, z: 0, albedo: 0.85 }
  - { type: box, name: yellow, center: [-70, 20], size: [60, 45, 20], albedo: [0.80, 0.70, 0.06] }
  - { type: box, name: cyan, center: [0, 20], size: [60, 45, 20], albedo: [0.07, 0.60, 0.70] }
  - { type: box, name: magenta, center: [70, 20], size: [60, 45, 20], albedo: [0.75, 0.08, 0.60] }
  - { type: box, name: pink, center: [-70, 100], size: [60, 45, 20], albedo: [0.85, 0.55, 0.55] }
  - { type: box, name: mint, center: [0, 100], size: [60, 45, 20], albedo: [0.55, 0.85, 0.65] }
  - { type: box, name: sky, center: [70, 100], size: [60, 45, 20], albedo: [0.55, 0.65, 0.85] }
