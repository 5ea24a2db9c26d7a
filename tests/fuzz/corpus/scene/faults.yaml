%YAML:1.0
---
drop_rate: 0.1
late_rate: 0.05
late_ms: 300
duplicate_rate: 0.1
stale_rate: 0.1
exposure_drift: 0.01
saturate_rate: 0.1
saturate_gain: 4
trigger_jitter_us: 50
trigger_miss_rate: 0.1
trigger_double_rate: 0.1
trigger_double_us: 500
usb_error_rate: 0.1
usb_open_fails: 0
