#!/usr/bin/env bash
# The main job on the simulated head, as a user would run it with the fringe
# command: make the pattern, compensate projector gamma and crosstalk on the
# reference plane, calibrate on planes of known height (checked on a gauge
# block), then scan the experiment scenes and compare with ground truth.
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

log "calibrate: reference plane, planes at 10, 20, 30, 40 mm; verify on the 25 mm gauge block"
"$fringe" calibrate --reference $S/plane_0.yaml \
	--targets $S/plane_10.yaml=10,$S/plane_20.yaml=20,$S/plane_30.yaml=30,$S/plane_40.yaml=40 \
	--pattern "$out/pattern/pattern.yaml" --profile "$out/compensation/profile.yaml" \
	--verify $S/gauge_block.yaml --out "$out/calib.yaml" --json > "$out/calibration.json"

rows=()
for sc in $scenes; do
	log "scan: $sc"
	# (A result folder is replaced as a whole; one of an older demo, without
	# the summary.json manifest, would be refused.)
	[ -f "$out/$sc/summary.json" ] && ! grep -q '"format":"fringe-result"' "$out/$sc/summary.json" && rm -rf "$out/$sc"
	"$fringe" scan --board sim --scene $S/$sc.yaml --calib "$out/calib.yaml" --out "$out/$sc" \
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
		grep -o '{"object":[^}]*}' "$out/$sc/summary.json" | while read -r o; do
			printf '  %-12s %8s %9.3f %8.3f %8s %8s %9.1f %7.2f\n' "$(field "$o" object)" "" \
				"$(field "$o" mean_abs_mm)" "$(field "$o" rms_mm)" "" "" \
				"$(awk "BEGIN{print 100*$(field "$o" coverage)}")" "$(awk "BEGIN{print 100*$(field "$o" gross_rate)}")"
		done
	fi
done
printf '\nresults in %s: calib.yaml, compensation/ (pattern, phase_error.png), and per scene\n' "$out"
printf 'height.png, height.tiff, mask.png, cloud.ply, preview.png, profile_*.csv/png, report.png and the\n'
printf 'summary.json manifest; <scene>.json is the scan'"'"'s summary, accuracy.json holds the table above.\n'
