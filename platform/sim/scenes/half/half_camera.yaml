%YAML:1.0
---
# A fragment, not a scene: the rig's camera at half its resolution, exactly as
# `fringe calibrate --camera-scale 0.5` and `fringe compensate --camera-scale
# 0.5` scale it (host/apps/fringe/calib_common.hpp, sim_scale_camera): width
# and height halved, focal lengths halved, principal point (c + 0.5) / 2 - 0.5,
# defocus blur halved. Same pose and distortion. The scenes beside it include a
# shipped scene and then this file, so `fringe scan` (which has no
# --camera-scale) runs on the half-size camera a half-scale calibration fits.
camera:
  width: 640
  height: 480
  fx: 2000
  fy: 2000
  cx: 321.35          # (643.2 + 0.5) / 2 - 0.5
  cy: 238.15          # (476.8 + 0.5) / 2 - 0.5
radiometry:
  blur_sigma_px: 0.35
