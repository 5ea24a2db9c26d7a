%YAML:1.0
---
format: libfringe-pattern
version: 1
width: 128
height: 96
orientation: horizontal
period_px: 6.5000000000000000e+00
k: 6
n: 2
v_lo: 20
v_hi: 230
colors:
   - [ 255, 0, 0 ]
   - [ 0, 255, 0 ]
   - [ 0, 0, 255 ]
   - [ 255, 0, 255 ]
   - [ 255, 255, 0 ]
   - [ 0, 255, 255 ]
count: 15
sequence: "010203040512131"
