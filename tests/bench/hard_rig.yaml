%YAML:1.0
---
# The thesis head with stronger imperfections than rig.yaml's defaults (issue
# 13, the independent renders): camera crosstalk up to the matrix below (each
# row sums to 1), 5 % ambient, 0.6 px blur. Scenes made by random_scenes.py
# and the accuracy benchmark's thesis scenes include it.
include: ../../platform/sim/scenes/rig.yaml
radiometry:
  crosstalk: [0.80, 0.17, 0.03,
              0.10, 0.80, 0.10,
              0.03, 0.17, 0.80]
  ambient: 0.05
  blur_sigma_px: 0.6
  gain: 0.90          # the crosstalk rows sum to 1 (rig.yaml's to ~1.2): the same exposure level
