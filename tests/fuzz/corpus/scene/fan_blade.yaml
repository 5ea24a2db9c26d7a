%YAML:1.0
---
# Experiment 3 (thesis): a fan blade, a twisted cambered thin plate, held with
# its span across the fringes (along y), its span axis 40 mm above the plane.
include: rig.yaml
name: fan_blade
objects:
  - { type: plane, name: reference, z: 0, albedo: 0.85 }
  - type: blade
    name: blade
    position: [0, 0, 40]     # root of the span axis
    yaw: 0
    span: 140
    chord_root: 70
    chord_tip: 45
    twist_root: 35           # deg, section angle about the span axis
    twist_tip: 8
    camber: 0.08             # of the chord
    thickness: 2.0
    chord_steps: 48
    span_steps: 140
    albedo: 0.75
