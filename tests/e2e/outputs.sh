#!/usr/bin/env bash
# Output checks on one demo-style scan of the simulated head at half
# camera size: the folder holds a PLY that the independent reader
# (tests/common/ply_dump.py, meshio) opens and that agrees with height.tiff
# point for point; binary, ASCII and organised PLY agree; height.png (16 bit,
# scale and offset in tEXt) and height.tiff agree within the documented
# precision; mask, preview, profiles and the stage report are valid images
# (tests/common/outputs_check.py, numpy + Pillow + own PNG/TIFF parsers, no
# OpenCV). Then the command line: every sub-command's --help (exit 0, usage
# and an example), no command / unknown command / bad option exit 2, missing
# file 3, unreadable or wrong-size frame 4, and a failed run leaves no partial
# or temporary file.
#
#   FRINGE=build/x86_64/bin/fringe BUILD=build/x86_64 bash tests/e2e/outputs.sh
. "$(dirname "$0")/../common/e2e_prologue.sh"
S=platform/sim/scenes

say "calibrate at camera scale 0.5, scan the fan blade with --outputs all and three profiles"
"$fringe" pattern --quiet --out "$work/pattern"
"$fringe" calibrate --quiet --reference $S/plane_0.yaml \
	--targets $S/plane_10.yaml=10,$S/plane_20.yaml=20,$S/plane_30.yaml=30,$S/plane_40.yaml=40 \
	--pattern "$work/pattern/pattern.yaml" --camera-scale 0.5 --out "$work/calib.yaml"
scan=$work/fan_blade
"$fringe" scan --quiet --board sim --scene $S/half/fan_blade.yaml --calib "$work/calib.yaml" --out "$scan" \
	--outputs all --profile "row:240;col:320;line:0,0,639,479" --json > "$scan.json"
points=$($py -c 'import json,sys; print(json.load(open(sys.argv[1]))["points"])' "$scan.json")
# The same frame (the scan's first capture is `fringe sim` with seed 1 under
# the calibration's pattern) decoded into ASCII and organised clouds.
"$fringe" sim --quiet --scene $S/half/fan_blade.yaml --pattern "$work/pattern/pattern.png" --seed 1 --out "$work/frame"
"$fringe" decode --quiet --calib "$work/calib.yaml" --out "$work/ascii" --outputs ply-ascii,tiff "$work/frame/frame.png"
"$fringe" decode --quiet --calib "$work/calib.yaml" --out "$work/organised" --outputs ply,tiff --organised \
	"$work/frame/frame.png"
for d in ascii organised; do
	if cmp -s "$scan/height.tiff" "$work/$d/height.tiff"; then
		say "  ok   decode ($d) of the scan's frame gives the scan's height.tiff"
	else
		bad "decode ($d) of the scan's frame gives another height.tiff than the scan"
	fi
done
for f in height.png height.tiff mask.png cloud.ply preview.png report.png profile_row240.csv profile_row240.png \
	profile_col320.csv profile_col320.png profile_line_0_0_639_479.csv profile_line_0_0_639_479.png; do
	[ -s "$scan/$f" ] || bad "$scan/$f missing or empty"
	grep -q "\"$scan/$f\"" "$scan.json" || bad "the scan's JSON does not list $f"
done
$py tests/common/outputs_check.py "$scan" --ascii "$work/ascii" --organised "$work/organised" \
	--points "$points" --profile-row 240 || fail=1

say "the command line"
expect() { # code description command...
	local want=$1 what=$2 rc=0
	shift 2
	"$@" > "$work/out.txt" 2> "$work/err.txt" || rc=$?
	if [ "$rc" = "$want" ]; then say "  ok   $what: exit $rc"; else bad "$what: exit $rc, expected $want"; fi
}
expect 2 "fringe without a command" "$fringe"
grep -q "usage: fringe <command>" "$work/out.txt" "$work/err.txt" || bad "fringe without a command prints no usage"
expect 0 "fringe --help" "$fringe" --help
cmds=$(sed -n '/^commands:/,/^$/p' "$work/out.txt" | awk 'NR > 1 && NF {print $1}')
for c in pattern sim scan decode calibrate calibrate-camera compensate stream eval devices; do
	grep -qx "$c" <<< "$cmds" || bad "fringe --help does not list the command $c"
done
say "  commands: $(echo $cmds)"
for c in $cmds; do
	expect 0 "fringe $c --help" "$fringe" "$c" --help
	grep -q "^usage: fringe $c" "$work/out.txt" || bad "fringe $c --help prints no 'usage: fringe $c' line"
	grep -q "^example" "$work/out.txt" || bad "fringe $c --help has no example"
	grep -A3 "^example" "$work/out.txt" | grep -q "fringe $c" || bad "fringe $c --help: the example does not run fringe $c"
done
expect 2 "an unknown command" "$fringe" frobnicate
grep -q "frobnicate" "$work/err.txt" || bad "the unknown-command message does not name it"
expect 2 "an unknown option" "$fringe" decode --calib "$work/calib.yaml" --out "$work/x" --bogus "$work/frame/frame.png"
grep -q -- "--bogus" "$work/err.txt" || bad "the unknown-option message does not name it"
expect 2 "a missing required option" "$fringe" scan
expect 3 "a missing frame" "$fringe" decode --calib "$work/calib.yaml" --out "$work/x" "$work/no-such-frame.png"
grep -q "no-such-frame.png" "$work/err.txt" || bad "the missing-frame message does not name the file"
expect 3 "a missing calibration" "$fringe" decode --calib "$work/no-such-calib.yaml" --out "$work/x" "$work/frame/frame.png"
printf 'not an image\n' > "$work/garbage.png"
expect 4 "an unreadable frame" "$fringe" decode --calib "$work/calib.yaml" --out "$work/bad1" "$work/garbage.png"
"$fringe" sim --quiet --scene $S/fan_blade.yaml --pattern "$work/pattern/pattern.png" --crop 0,0,320,240 \
	--out "$work/small"
expect 4 "a frame of the wrong size" "$fringe" decode --calib "$work/calib.yaml" --out "$work/bad2" "$work/small/frame.png"
grep -q "320x240" "$work/err.txt" || bad "the wrong-size message does not give the size"
# Failed runs leave no output and no temporary file behind.
for d in bad1 bad2; do
	left=$({ find "$work/$d" -type f 2> /dev/null || true; } | wc -l)
	[ "$left" = 0 ] && say "  ok   the failed decode left no file in $d" || bad "the failed decode left $left files in $d"
done
left=$(find "$work" -name '*.tmp*' -o -name '.*~' | wc -l)
[ "$left" = 0 ] && say "  ok   no temporary files anywhere under $work" || bad "$left temporary files under $work"
# An output folder that cannot be made: exit 10 (output), nothing written.
touch "$work/a-file"
expect 10 "an output folder that is a file" "$fringe" decode --calib "$work/calib.yaml" --out "$work/a-file/sub" \
	"$work/frame/frame.png"

say "$(elapsed) s"
if [ $fail = 0 ]; then say "all checks passed"; else say "FAILED"; fi
exit $fail
