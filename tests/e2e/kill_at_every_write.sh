#!/usr/bin/env bash
# Kill-at-every-write test, in the spirit of littlefs's power-loss
# tests. `decode`, `scan`, `calibrate` and `stream --latest` run under a fault
# injector (tests/faults/inject.c, LD_PRELOAD) that interrupts the process at
# its Nth write(), fsync(), rename() or renameat2() call, for every N the
# command makes, with each of SIGKILL, SIGINT, ENOSPC and EIO. After each run
# the target must hold the old or the new complete set (the result folder's
# summary.json lists exactly its files, sizes and CRC-32s:
# tests/faults/check_set.py; the calibration file is the old one or loads),
# a clean exit code (0, 10 for ENOSPC/EIO, 130 for SIGINT, 137 for SIGKILL), no
# temporary file left, and after a SIGKILL the next run removes what the
# killed one left and publishes the new set.
#
# In `make test` a quick subset runs (every STRIDE-th point, kinds in turn);
# `make faults` runs every point with every kind (FAULTS_FULL=1).
#
#   FRINGE=build/x86_64/bin/fringe BUILD=build/x86_64 [FAULTS_FULL=1] bash tests/e2e/kill_at_every_write.sh
set -uo pipefail
FRINGE=${FRINGE:?set FRINGE to the fringe binary}
BUILD=${BUILD:?set BUILD to the build folder}
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
SHIM=$BUILD/tests/faults/inject.so
CHECK="/usr/bin/python3 $ROOT/tests/faults/check_set.py"
FULL=${FAULTS_FULL:-0}
STRIDE=${FAULTS_STRIDE:-8}
if [ -n "${SANITIZE:-}" ]; then
	echo "kill_at_every_write: skipped under SANITIZE=$SANITIZE (the preloaded injector cannot come before the sanitizer runtime)"
	exit 0
fi
[ -f "$SHIM" ] || { echo "kill_at_every_write: $SHIM missing (make $SHIM)"; exit 1; }
T=$(mktemp -d "${TMPDIR:-/tmp}/fringe-faults.XXXXXX")
trap 'rm -rf "$T"' EXIT
cd "$T"
die() { echo "kill_at_every_write: setup failed: $*"; exit 1; }

# ---- fixtures: the rig with a 128 x 32 camera (as tests/e2e/bad_input.sh) ----
cat > small_rig.yaml <<YAML
%YAML:1.0
---
include: $ROOT/platform/sim/scenes/rig.yaml
camera: { width: 128, height: 32, fx: 2000, cx: 63.5, cy: 15.5, look_at: [8, 66, 0] }
YAML
for s in plane_0 plane_10 plane_20 cuboid_beam fan_blade; do
	sed "s#^include: rig.yaml#include: $T/small_rig.yaml#" "$ROOT/platform/sim/scenes/$s.yaml" > $s.yaml
done
# (the fan blade stands above the volume that planes at 10 and 20 mm give by default)
"$FRINGE" calibrate --quiet --reference plane_0.yaml --targets plane_10.yaml=10,plane_20.yaml=20 --volume -20,120 \
	--out cal.yaml || die calibrate
# calibrate is run writing the compact form (its default name, calib.fcal).
"$FRINGE" calibrate --quiet --convert cal.yaml --out cal.fcal || die "calibrate --convert"
"$FRINGE" pattern --quiet --out pat || die pattern
"$FRINGE" sim --quiet --scene cuboid_beam.yaml --pattern pat/pattern.png --seed 1 --out a || die "sim a"
"$FRINGE" sim --quiet --scene fan_blade.yaml --pattern pat/pattern.png --seed 2 --out b || die "sim b"
mkdir -p fa fb && cp a/frame.png fa/frame.png && cp b/frame.png fb/frame.png

# ---- the commands: old state, then the run under test ----------------------
# Each OLD_<cmd> makes the previous result at the target, RUN_<cmd> the new.
OUTS="--outputs all --profile row:16"
old_decode() { rm -rf out && "$FRINGE" decode --quiet --calib cal.yaml $OUTS --out out/r fa/frame.png; }
run_decode() { "$FRINGE" decode --quiet --calib cal.yaml $OUTS --out out/r fb/frame.png; }
old_scan() { rm -rf out && "$FRINGE" scan --quiet --scene cuboid_beam.yaml --calib cal.yaml $OUTS --out out/r; }
run_scan() { "$FRINGE" scan --quiet --scene fan_blade.yaml --calib cal.yaml $OUTS --out out/r; }
old_calibrate() { rm -rf out && mkdir out && cp cal.fcal out/cal.fcal; }
run_calibrate() {
	"$FRINGE" calibrate --quiet --reference plane_0.yaml --targets plane_10.yaml=10 --out out/cal.fcal
}
old_stream() { rm -rf out && "$FRINGE" stream --quiet --scene cuboid_beam.yaml --calib cal.yaml --frames 1 --out out --latest; }
run_stream() { "$FRINGE" stream --quiet --scene fan_blade.yaml --calib cal.yaml --frames 3 --out out --latest; }

# The target holds the old or the new complete set; $1 = command, $2 = exit code.
check_target() {
	local cmd=$1 rc=$2 got
	case $cmd in
	decode|scan)
		got=$($CHECK out/r) || { echo "$got"; return 1; }
		case $cmd:$got in
		decode:fa/frame.png|scan:cuboid_beam.yaml) [ "$rc" != 0 ] || { echo "exit 0 but the old set"; return 1; } ;;
		decode:fb/frame.png|scan:fan_blade.yaml) ;;
		*) echo "the set of another frame: $got"; return 1 ;;
		esac ;;
	stream)
		got=$($CHECK out/latest) || { echo "$got"; return 1; } ;;
	calibrate)
		[ -f out/cal.fcal ] || { echo "no calibration file"; return 1; }
		if ! cmp -s out/cal.fcal cal.fcal || [ "$rc" = 0 ]; then
			"$FRINGE" decode --quiet --calib out/cal.fcal --outputs tiff --out "$T/load" fa/frame.png ||
				{ echo "the calibration file does not load"; return 1; }
			rm -rf "$T/load"
		fi ;;
	esac
	return 0
}
temps() { find out -name '.*.tmp*' 2>/dev/null | head -3 | tr '\n' ' '; }

total_points=0 total_runs=0 failures=0
declare -A outcome
for cmd in decode scan calibrate stream; do
	old_$cmd > /dev/null 2>&1 || die "old $cmd"
	rm -f count.txt
	FRINGE_FAULT_COUNT=$T/count.txt LD_PRELOAD=$SHIM run_$cmd > /dev/null 2>&1 || die "counting run of $cmd"
	points=$(tail -1 count.txt)
	total_points=$((total_points + points))
	runs=0 kinds_run=""
	for ((n = 1; n <= points; n++)); do
		if [ "$FULL" = 1 ]; then kinds="kill int enospc eio"
		elif [ $(( (n - 1) % STRIDE )) = 0 ] || [ $n = "$points" ]; then
			k=(kill int enospc eio); kinds=${k[$(( (n / STRIDE) % 4 ))]}
		else continue; fi
		for kind in $kinds; do
			old_$cmd > /dev/null 2>&1 || die "old $cmd"
			rc=0
			FRINGE_FAULT_AT=$n FRINGE_FAULT_KIND=$kind LD_PRELOAD=$SHIM run_$cmd > run.out 2> run.err || rc=$?
			runs=$((runs + 1))
			why=""
			case $kind:$rc in
			kill:137|kill:0|int:130|enospc:10|enospc:0|eio:10|eio:0) ;;
			*) why="exit $rc ($(head -c 200 run.err | tr '\n' ' '))" ;;
			esac
			[ -n "$why" ] || why=$(check_target $cmd $rc) || true
			if [ -z "$why" ] && [ "$kind" != kill ] && [ -n "$(temps)" ]; then why="temporary files left: $(temps)"; fi
			if [ -z "$why" ] && [ "$kind" = kill ]; then
				# The next run removes what the killed one left, and publishes.
				rc2=0
				run_$cmd > run.out 2> run.err || rc2=$?
				if [ $rc2 != 0 ]; then why="the run after the kill exits $rc2: $(head -c 200 run.err)"
				elif [ -n "$(temps)" ]; then why="the run after the kill left temporary files: $(temps)"
				else why=$(check_target $cmd 0) || true; fi
			fi
			key="$cmd $kind exit $rc"
			outcome[$key]=$(( ${outcome[$key]:-0} + 1 ))
			if [ -n "$why" ]; then
				failures=$((failures + 1))
				echo "  FAIL  $cmd: $kind at point $n of $points: $why"
			fi
		done
	done
	total_runs=$((total_runs + runs))
	printf '  %-10s %3d injection points, %4d faulted runs\n' "$cmd" "$points" "$runs"
done
# A reader of stream --latest, opening the folder once per snapshot, sees one
# complete set each time (or, while the replaced set is being removed, files
# vanish under it: it retries), never files of two frames.
rm -rf out
"$FRINGE" stream --quiet --scene fan_blade.yaml --calib cal.yaml --frames 40 --out out --latest > /dev/null 2>&1 & spid=$!
/usr/bin/python3 - "$ROOT/tests/faults/check_set.py" $spid > reader.txt <<'PY'
import os, subprocess, sys
check, pid = sys.argv[1], int(sys.argv[2])
ok = mixed = vanished = 0
def alive():
    try:
        os.kill(pid, 0); return True
    except OSError:
        return False
while alive():
    r = subprocess.run([sys.executable, check, 'out/latest'], capture_output=True, text=True)
    if r.returncode == 0: ok += 1
    elif 'No such file' in r.stdout or 'no folder' in r.stdout or 'no readable' in r.stdout: vanished += 1
    else:
        mixed += 1; print(r.stdout.strip(), file=sys.stderr)
print(ok, mixed, vanished)
PY
wait $spid
read -r snap_ok snap_mixed snap_gone < reader.txt
echo "  reader of stream --latest: $snap_ok complete snapshots, $snap_mixed mixed, $snap_gone retried (set being replaced)"
if [ "${snap_mixed:-1}" != 0 ] || [ "${snap_ok:-0}" = 0 ]; then failures=$((failures + 1)); echo "  FAIL  reader saw mixed sets"; fi
echo "kill_at_every_write: outcomes (command, fault, exit code: runs; each left the old or the new complete set):"
for k in "${!outcome[@]}"; do echo "    $k: ${outcome[$k]}"; done | sort
echo "kill_at_every_write: $total_points points, $total_runs faulted runs$([ "$FULL" = 1 ] || echo " (quick subset: every ${STRIDE}th point, FAULTS_FULL=1 for all)"), $failures failed"
[ $failures = 0 ]
