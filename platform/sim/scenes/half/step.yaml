%YAML:1.0
---
# ../step.yaml seen by the half-resolution camera (half_camera.yaml); for the
# end-to-end tests (tests/e2e/accuracy.sh), which calibrate with --camera-scale 0.5.
include: [../step.yaml, half_camera.yaml]
name: step
