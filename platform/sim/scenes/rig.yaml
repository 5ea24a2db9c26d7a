%YAML:1.0
---
# The thesis-like scanner head (docs/method.md §1, §9). Every scene
# includes this file and adds its objects (and may override any key).
#
# World: reference plane z = 0, z up, mm. The XGA projector hangs 600 mm above
# the plane with its optical axis normal to it; its lens offset (principal
# point near the bottom of the image) throws the image to +y, so the lit area
# on the plane is x -110..110, y -16..148 mm. The camera sits 200 mm beside it
# along the projector's x (the fringe-coding direction) and looks at the middle
# of the lit area.
projector:
  width: 1024
  height: 768
  fx: 2800            # px; 1024 px cover 219 mm on the plane
  cy: 691.2           # lens offset: 90 % of the image height
  cx: 511.5
  position: [0, 0, 600]
  look_at: [0, 0, 0]  # axis normal to the plane
  right: [1, 0, 0]    # projector +x = world +x (fringe-coding direction)
camera:
  width: 1280
  height: 960
  fx: 4000            # px
  cx: 643.2           # principal point slightly off centre
  cy: 476.8
  k1: -0.06           # mild barrel distortion
  k2: 0.02
  position: [200, 0, 600]
  look_at: [8, 66, 0]
  right: [1, 0, 0]
radiometry:
  gamma: 2.2
  # camera channel (rows R, G, B) response to projector channel (columns)
  crosstalk: [1.00, 0.12, 0.10,
              0.13, 1.00, 0.12,
              0.10, 0.15, 1.00]
  ambient: 0.02       # fraction of full projector white
  gain: 0.80          # DN = 255 * gain * radiance (full white on albedo 0.85: ~220 DN)
  exposure_us: 10000
  lambert: 1
  blur_sigma_px: 0.7
  electrons_per_dn: 40
  read_noise_dn: 2.0
  black_level_dn: 0
render:
  supersample: 3
  supersample_all: 0
  depth_jump_mm: 1.0
