%YAML:1.0
---
format: libfringe-pattern
version: 1
width: 1024
height: 768
orientation: vertical
period_px: 16.
k: 3
n: 4
v_lo: 0
v_hi: 255
colors:
   - [ 255, 0, 0 ]
   - [ 0, 255, 0 ]
   - [ 0, 0, 255 ]
count: 64
sequence: "0000100020011001200210022010102011101120121012202021102120221022"
