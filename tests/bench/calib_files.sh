#!/bin/bash
# Calibration file size and load time, YAML against compact, at 1280 x 960
# (the sim rig's camera) and 4056 x 3040 (12.3 Mpx, the same rig with a
# sensor of that size: the same field of view, fx and principal point scaled).
# Each calibration is made by `fringe calibrate` (per-pixel model, planes at
# 10 and 20 mm) and written as YAML; `fringe calibrate --convert` writes the
# compact file from it; bench_calib_load times RUNS loads of each (median).
# The big calibration takes minutes: run by `make bench-calib`, never by
# `make test`. SIZES="1280x960 4056x3040" by default.
set -euo pipefail
: "${FRINGE:?}" "${LOADER:?}" "${OUT:=out/bench-calib}" "${RUNS:=5}" "${SIZES:=1280x960 4056x3040}"
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
S=$ROOT/platform/sim/scenes
mkdir -p "$OUT"
files=()
for size in $SIZES; do
	w=${size%x*} h=${size#*x}
	d=$OUT/$size
	mkdir -p "$d"
	# The rig's camera (platform/sim/scenes/rig.yaml: 1280 x 960, fx 4000,
	# principal point 643.2, 476.8), scaled to w x h.
	cam=$(awk -v w="$w" -v h="$h" 'BEGIN { sx = w / 1280; sy = h / 960;
		printf "camera: { width: %d, height: %d, fx: %.4f, cx: %.4f, cy: %.4f, k1: -0.06, k2: 0.02, ", w, h, 4000 * sx, 643.2 * sx, 476.8 * sy;
		printf "position: [200, 0, 600], look_at: [8, 66, 0], right: [1, 0, 0] }\n" }')
	for p in plane_0 plane_10 plane_20; do
		printf '%%YAML:1.0\n---\ninclude: %s/%s.yaml\n%s\n' "$S" "$p" "$cam" > "$d/$p.yaml"
	done
	if [ ! -f "$d/calib.yaml" ]; then
		echo "bench-calib: fringe calibrate at $size (YAML)"
		/usr/bin/time -f "bench-calib: calibrate at $size took %e s" "$FRINGE" calibrate --quiet \
			--reference "$d/plane_0.yaml" --targets "$d/plane_10.yaml=10,$d/plane_20.yaml=20" \
			--model per-pixel --out "$d/calib.yaml"
	fi
	"$FRINGE" calibrate --quiet --convert "$d/calib.yaml" --out "$d/calib.fcal"
	files+=("$d/calib.yaml" "$d/calib.fcal")
done
"$LOADER" --runs "$RUNS" "${files[@]}"
