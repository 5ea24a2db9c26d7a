#!/usr/bin/env bash
# The main job on the simulated head, as a user would run it with the fringe
# command: make the pattern, compensate projector gamma and crosstalk on the
# reference plane, calibrate the camera from chessboard views, calibrate on
# planes of known height (checked on a gauge block), then scan the experiment
# scenes and compare with ground truth.
#
#   FRINGE=build/x86_64/bin/fringe OUT=out/demo platform/sim/demo.sh
set -euo pipefail
fringe=${FRINGE:?set FRINGE to the fringe binary}
out=${OUT:-out/demo}
S=platform/sim/scenes
scenes=${DEMO_SCENES:-"cuboid_beam fan_blade sphere step coloured"}
# scenes whose table rows are followed by one row per object (plane and each block)
split=${DEMO_SPLIT:-"coloured coloured_pastel colour_checker checkerboard"}
mkdir -p "$out"
log() { printf '\n== %s\n' "$*" >&2; }

log "pattern: De Bruijn k=3 n=4, period 16 px on the XGA projector"
"$fringe" pattern --width 1024 --height 768 --out "$out/pattern"

log "compensate: pre-distort the pattern on the bare reference plane"
"$fringe" compensate --scene $S/plane_0.yaml --pattern "$out/pattern/pattern.yaml" \
	--out "$out/compensation" --json > "$out/compensation.json"

log "calibrate-camera: 15 views of a chessboard, then the board lying on the plane"
views=$(ls $S/camera/board_[0-9]*.yaml | paste -sd, -)
"$fringe" calibrate-camera --views "$views" --plane $S/camera/board_plane.yaml --report "$out/camera" \
	--out "$out/camera.yaml" --json > "$out/camera_calibration.json"

log "calibrate: reference plane, the projector from 9 chessboard views under the pattern, planes at 10, 20, 30, 40 mm; verify on the 25 mm gauge block"
pviews=$(ls $S/projector/board_*.yaml | paste -sd, -)
"$fringe" calibrate --reference $S/plane_0.yaml --camera "$out/camera.yaml" --projector-views "$pviews" \
	--targets $S/plane_10.yaml=10,$S/plane_20.yaml=20,$S/plane_30.yaml=30,$S/plane_40.yaml=40 \
	--pattern "$out/pattern/pattern.yaml" --profile "$out/compensation/profile.yaml" \
	--verify $S/gauge_block.yaml --report "$out/camera" --out "$out/calib.fcal" --json > "$out/calibration.json"

# The camera calibration against the simulator's camera, and the lateral
# accuracy of the gauge block's cloud with the calibrated camera.
cj=$(cat "$out/camera_calibration.json")
val() { grep -o "\"$2\":[^,}]*" <<< "$1" | head -1 | sed 's/^[^:]*://'; } # the first $2 in JSON $1
truth=$(grep -o '"sim_truth":{[^}]*}' <<< "$cj")
lateral=$(grep -o '"lateral_rms_mm":[^,}]*' "$out/calibration.json" | sed 's/.*://')
printf '{"views":%s,"rms_px":%s,"fx":%s,"fy":%s,"cx":%s,"cy":%s,"focal_error_percent":%s,"principal_point_error_px":%s,"lateral_rms_mm":%s}\n' \
	"$(val "$cj" views)" "$(val "$cj" rms_px)" "$(val "$cj" fx)" "$(val "$cj" fy)" "$(val "$cj" cx)" "$(val "$cj" cy)" \
	"$(val "$truth" focal_error_percent)" "$(val "$truth" principal_point_error_px)" "$lateral" > "$out/camera.json"

# The projector calibration against the simulator's projector (the same
# calibration: its geometric model is the fitted projector's).
pj=$(grep -o '"projector":{.*}}' "$out/calibration.json")
ptruth=$(grep -o '"sim_truth":{[^}]*}' <<< "$pj")
printf '{"views":%s,"rms_px":%s,"f_px":%s,"c_px":%s,"tilt_deg":%s,"f_error_percent":%s,"c_error_px":%s,"centre_error_mm":%s,"rotation_error_deg":%s,"true_tilt_deg":%s,"geometric_vs_per_pixel_mm":%s}\n' \
	"$(val "$pj" views)" "$(val "$pj" rms_px)" "$(val "$pj" f_px)" "$(val "$pj" c_px)" "$(val "$pj" tilt_deg)" \
	"$(val "$ptruth" f_error_percent)" "$(val "$ptruth" c_error_px)" "$(val "$ptruth" centre_error_mm)" \
	"$(val "$ptruth" rotation_error_deg)" "$(val "$ptruth" tilt_deg)" \
	"$(grep -o '"geometric_vs_per_pixel_mm":[^,}]*' "$out/calibration.json" | sed 's/.*://')" > "$out/projector.json"

rows=()
for sc in $scenes; do
	log "scan: $sc"
	# (A result folder is replaced as a whole; one of an older demo, without
	# the summary.json manifest, would be refused.)
	[ -f "$out/$sc/summary.json" ] && ! grep -q '"format":"fringe-result"' "$out/$sc/summary.json" && rm -rf "$out/$sc"
	"$fringe" scan --board sim --scene $S/$sc.yaml --calib "$out/calib.fcal" --out "$out/$sc" \
		--outputs all --profile "row:480;col:640" --eval --json > "$out/$sc.json"
	rows+=("$(grep -o '"accuracy":{[^}]*}' "$out/$sc.json" | sed 's/^"accuracy"://')")
done
{
	printf '['
	sep=
	for r in "${rows[@]}"; do printf '%s%s' "$sep" "$r"; sep=','; done
	printf ']\n'
} > "$out/accuracy.json"

# The accuracy table, from the JSON just written.
field() { sed -n "s/.*\"$2\":\\([^,}]*\\).*/\\1/p" <<< "$1" | tr -d '"'; }
printf '\naccuracy against ground truth (mm; coverage and gross errors in %%)\n'
printf '%-14s %8s %9s %8s %8s %8s %9s %7s\n' scene mean mean-abs rms p95 max coverage gross
for r in "${rows[@]}"; do
	printf '%-14s %8.3f %9.3f %8.3f %8.3f %8.3f %9.1f %7.2f\n' "$(field "$r" scene)" \
		"$(field "$r" mean_mm)" "$(field "$r" mean_abs_mm)" "$(field "$r" rms_mm)" "$(field "$r" p95_mm)" \
		"$(field "$r" max_mm)" "$(awk "BEGIN{print 100*$(field "$r" coverage)}")" \
		"$(awk "BEGIN{print 100*$(field "$r" gross_rate)}")"
	sc=$(field "$r" scene)
	if [[ " $split " == *" $sc "* ]]; then
		grep -o '{"object":[^}]*}' "$out/$sc.json" | while read -r o; do
			printf '  %-12s %8s %9.3f %8.3f %8s %8s %9.1f %7.2f\n' "$(field "$o" object)" "" \
				"$(field "$o" mean_abs_mm)" "$(field "$o" rms_mm)" "" "" \
				"$(awk "BEGIN{print 100*$(field "$o" coverage)}")" "$(awk "BEGIN{print 100*$(field "$o" gross_rate)}")"
		done
	fi
done
cam=$(cat "$out/camera.json")
printf '\ncamera calibration from %s board views against the simulated camera\n' "$(val "$cam" views)"
printf '%-28s %10.4f\n' "reprojection RMS px" "$(val "$cam" rms_px)" "focal error %" "$(val "$cam" focal_error_percent)" \
	"principal point error px" "$(val "$cam" principal_point_error_px)" "lateral RMS mm (gauge block)" "$(val "$cam" lateral_rms_mm)"
pr=$(cat "$out/projector.json")
printf '\nprojector calibration from %s board views under the pattern against the simulated projector\n' "$(val "$pr" views)"
printf '%-40s %10.4f\n' "column residual RMS px" "$(val "$pr" rms_px)" "focal error %" "$(val "$pr" f_error_percent)" \
	"principal point (column) error px" "$(val "$pr" c_error_px)" "centre error mm (off its line)" "$(val "$pr" centre_error_mm)" \
	"rotation error deg" "$(val "$pr" rotation_error_deg)" "axis tilt vs plane normal deg" "$(val "$pr" tilt_deg)" \
	"  true tilt deg" "$(val "$pr" true_tilt_deg)" "geometric vs per-pixel, planes, RMS mm" "$(val "$pr" geometric_vs_per_pixel_mm)"
printf '\nresults in %s: camera.yaml, camera.json, camera/ (corners, residuals, projector residuals), calib.fcal, projector.json,\ncompensation/ (pattern, phase_error.png), and per scene\n' "$out"
printf 'height.png, height.tiff, mask.png, cloud.ply, preview.png, profile_*.csv/png, report.png and the\n'
printf 'summary.json manifest; <scene>.json is the scan'"'"'s summary, accuracy.json holds the table above.\n'
