#!/usr/bin/env bash
# The guided camera calibration on the simulated head, non-interactive
# (stdin not a terminal): `fringe calibrate-camera --board sim` with the
# first five poses, each pose showing its board scene from
# platform/sim/scenes/camera/, then the board on the plate. Checks: every
# pose found with live feedback, the views saved with --save-views give the
# same camera file when run again from files (the same calibration and
# checks), and the fit is close to the simulator's camera. Then a pose
# without the board: the message names the pose, the pose is asked again,
# and after the attempts exit 6 with no camera file written. Under SANITIZE
# only that case runs (two renders; the full run renders six frames, ~15 s).
#
#   FRINGE=build/x86_64/bin/fringe BUILD=build/x86_64 bash tests/e2e/camera_guided.sh
. "$(dirname "$0")/../common/e2e_prologue.sh"
S=platform/sim/scenes/camera
jget() { $py -c 'import json,sys; d=json.load(open(sys.argv[1])); print(eval(sys.argv[2], {}, d))' "$1" "$2"; }

if [ -z "${SANITIZE:-}" ]; then
say "guided capture: poses 1-5 and the plate on the simulated head"
scenes="$S/board_01.yaml,$S/board_02.yaml,$S/board_03.yaml,$S/board_04.yaml,$S/board_05.yaml,$S/board_plane.yaml"
"$fringe" calibrate-camera --board sim --scene "$scenes" --poses 5 --light 0 --save-views "$work/views" \
	--out "$work/guided.yaml" --json < /dev/null > "$work/guided.json" 2> "$work/guided.err" ||
	{ bad "guided run failed"; cat "$work/guided.err"; }
grep -q "stdin is not a terminal: each pose is captured at once" "$work/guided.err" ||
	bad "the non-interactive choice is not said"
[ "$(grep -c '^  board found: 54 corners' "$work/guided.err")" = 5 ] || bad "live feedback: not 5 poses found"
grep -q "coverage now: no corners yet in the top left" "$work/guided.err" || bad "no coverage feedback"
grep -q "board found on the plate" "$work/guided.err" || bad "the plane view is not reported"
for f in view_01 view_02 view_03 view_04 view_05 plane; do
	[ -s "$work/views/$f.png" ] || bad "--save-views: $f.png missing"
done

say "the saved views again, from files: the same camera"
"$fringe" calibrate-camera --quiet --views "$(ls "$work"/views/view_*.png | paste -sd,)" \
	--plane "$work/views/plane.png" --out "$work/files.yaml" --json < /dev/null > "$work/files.json"
for k in fx fy cx cy k1 k2 rms_px plane_rms_px camera_height_mm; do
	[ "$(jget "$work/guided.json" $k)" = "$(jget "$work/files.json" $k)" ] ||
		bad "$k: guided $(jget "$work/guided.json" $k), from files $(jget "$work/files.json" $k)"
done
diff <(grep -v calibration_time "$work/guided.yaml") <(grep -v calibration_time "$work/files.yaml") > /dev/null ||
	bad "the camera files differ"

# Against the simulator's camera (5 views: looser than the 15-view targets of check_camera).
fe=$(jget "$work/guided.json" 'sim_truth["focal_error_percent"]')
pe=$(jget "$work/guided.json" 'sim_truth["principal_point_error_px"]')
he=$(jget "$work/guided.json" 'abs(sim_truth["camera_height_error_mm"])')
say "focal error $fe %, principal point error $pe px, camera height error $he mm"
$py -c "import sys; sys.exit(not ($fe <= 0.1 and $pe <= 2.5 and $he <= 0.5))" || bad "fit too far from the truth"
fi

say "a pose without the board: named, asked again, exit 6, no file"
set +e
"$fringe" calibrate-camera --board sim --scene "$S/board_room.yaml,$S/board_02.yaml,$S/board_03.yaml,$S/board_04.yaml,$S/board_05.yaml,$S/board_plane.yaml" \
	--poses 5 --light 0 --attempts 2 --out "$work/none.yaml" < /dev/null > /dev/null 2> "$work/none.err"
rc=$?
set -e
[ $rc = 6 ] || bad "no board: exit $rc, expected 6"
[ ! -e "$work/none.yaml" ] || bad "no board: a camera file was written"
[ "$(grep -c '^  refused: pose 1 of 5 (centre): no 9 x 6 chessboard' "$work/none.err")" = 2 ] ||
	{ bad "no board: not refused twice naming the pose"; cat "$work/none.err"; }
[ "$(grep -c '^pose 1 of 5 (centre): hold the board' "$work/none.err")" = 2 ] || bad "no board: the pose is not asked again"
grep -q "error: pose 1 of 5 (centre): the board was not found in 2 attempts" "$work/none.err" ||
	bad "no board: the final message does not name the pose"
ls "$work" | grep -q '\.tmp' && bad "a temporary file was left"

say "$(elapsed) s"
[ $fail = 0 ] && say "ok"
exit $fail
