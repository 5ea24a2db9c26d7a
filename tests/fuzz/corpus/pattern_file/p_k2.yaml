%YAML:1.0
---
format: libfringe-pattern
version: 1
width: 256
height: 64
orientation: vertical
period_px: 8.
k: 2
n: 5
v_lo: 0
v_hi: 255
colors:
   - [ 255, 0, 0 ]
   - [ 0, 255, 0 ]
count: 32
sequence: "00000100011001010011101011011111"
