%YAML:1.0
---
# ../cuboid_beam.yaml seen by the half-resolution camera (half_camera.yaml); for the
# end-to-end tests (tests/e2e/accuracy.sh), which calibrate with --camera-scale 0.5.
include: [../cuboid_beam.yaml, half_camera.yaml]
name: cuboid_beam
