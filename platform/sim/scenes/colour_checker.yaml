%YAML:1.0
---
# A colour checker: 24 patches (30 x 30 mm, 0.2 mm thick, 4 mm apart) on a black card
# 1 mm thick, in 4 rows of 6 like the classic chart. Patch reflectances are rough
# camera-RGB values of the chart's colours (not a colorimetric reference): saturated,
# pastel, skin and neutral surfaces side by side. Patches are narrower than two of the
# colour stage's windows (libfringe/src/colour.c), so this is where it is tested hardest.
include: rig.yaml
name: colour_checker
objects:
  - { type: plane, name: reference, z: 0, albedo: 0.85 }
  - { type: box, name: card, center: [0, 66], size: [210, 140, 1], albedo: 0.05 }
  - { type: box, name: dark_skin, center: [-85, 15], size: [30, 30, 0.2], base: 1, albedo: [0.17, 0.08, 0.06] }
  - { type: box, name: light_skin, center: [-51, 15], size: [30, 30, 0.2], base: 1, albedo: [0.55, 0.32, 0.25] }
  - { type: box, name: blue_sky, center: [-17, 15], size: [30, 30, 0.2], base: 1, albedo: [0.12, 0.20, 0.34] }
  - { type: box, name: foliage, center: [17, 15], size: [30, 30, 0.2], base: 1, albedo: [0.10, 0.15, 0.06] }
  - { type: box, name: blue_flower, center: [51, 15], size: [30, 30, 0.2], base: 1, albedo: [0.24, 0.22, 0.44] }
  - { type: box, name: bluish_green, center: [85, 15], size: [30, 30, 0.2], base: 1, albedo: [0.13, 0.52, 0.41] }
  - { type: box, name: orange, center: [-85, 49], size: [30, 30, 0.2], base: 1, albedo: [0.68, 0.20, 0.03] }
  - { type: box, name: purplish_blue, center: [-51, 49], size: [30, 30, 0.2], base: 1, albedo: [0.07, 0.11, 0.39] }
  - { type: box, name: moderate_red, center: [-17, 49], size: [30, 30, 0.2], base: 1, albedo: [0.55, 0.08, 0.12] }
  - { type: box, name: purple, center: [17, 49], size: [30, 30, 0.2], base: 1, albedo: [0.10, 0.04, 0.14] }
  - { type: box, name: yellow_green, center: [51, 49], size: [30, 30, 0.2], base: 1, albedo: [0.35, 0.50, 0.05] }
  - { type: box, name: orange_yellow, center: [85, 49], size: [30, 30, 0.2], base: 1, albedo: [0.77, 0.36, 0.02] }
  - { type: box, name: blue, center: [-85, 83], size: [30, 30, 0.2], base: 1, albedo: [0.02, 0.05, 0.29] }
  - { type: box, name: green, center: [-51, 83], size: [30, 30, 0.2], base: 1, albedo: [0.06, 0.30, 0.07] }
  - { type: box, name: red, center: [-17, 83], size: [30, 30, 0.2], base: 1, albedo: [0.45, 0.03, 0.04] }
  - { type: box, name: yellow, center: [17, 83], size: [30, 30, 0.2], base: 1, albedo: [0.85, 0.58, 0.01] }
  - { type: box, name: magenta, center: [51, 83], size: [30, 30, 0.2], base: 1, albedo: [0.52, 0.08, 0.30] }
  - { type: box, name: cyan, center: [85, 83], size: [30, 30, 0.2], base: 1, albedo: [0.01, 0.24, 0.38] }
  - { type: box, name: white, center: [-85, 117], size: [30, 30, 0.2], base: 1, albedo: [0.88, 0.88, 0.86] }
  - { type: box, name: neutral_8, center: [-51, 117], size: [30, 30, 0.2], base: 1, albedo: [0.58, 0.58, 0.58] }
  - { type: box, name: neutral_6.5, center: [-17, 117], size: [30, 30, 0.2], base: 1, albedo: [0.36, 0.36, 0.36] }
  - { type: box, name: neutral_5, center: [17, 117], size: [30, 30, 0.2], base: 1, albedo: [0.19, 0.19, 0.19] }
  - { type: box, name: neutral_3.5, center: [51, 117], size: [30, 30, 0.2], base: 1, albedo: [0.09, 0.09, 0.09] }
  - { type: box, name: black, center: [85, 117], size: [30, 30, 0.2], base: 1, albedo: [0.03, 0.03, 0.03] }
