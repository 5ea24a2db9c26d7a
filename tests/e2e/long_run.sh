#!/usr/bin/env bash
# Long run: `fringe stream` on the simulated head with faults
# injected at random, on a low-resolution rig (camera 128 x 32) so it runs at
# the simulated camera's pace. Checks that it ends cleanly after the asked
# number of frames, that every frame is accounted for in the summary, and
# that memory stays flat (VmRSS from /proc sampled while it runs).
#   LONG_RUN_FRAMES=N (default 80; thousands for a real soak)
#   LONG_RUN_RSS_GROWTH_KB (default 4096): allowed growth from the first
#   quarter of the run to its end.
set -uo pipefail
FRINGE=${FRINGE:?set FRINGE to the fringe binary}
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
FRAMES=${LONG_RUN_FRAMES:-80}
GROWTH_KB=${LONG_RUN_RSS_GROWTH_KB:-4096}
T=$(mktemp -d "${TMPDIR:-/tmp}/fringe-longrun.XXXXXX")
trap 'rm -rf "$T"' EXIT
cd "$T"
cat > small_rig.yaml <<YAML
%YAML:1.0
---
include: $ROOT/platform/sim/scenes/rig.yaml
camera: { width: 128, height: 32, fx: 2000, cx: 63.5, cy: 15.5, look_at: [8, 66, 0] }
YAML
for s in plane_0 plane_10 plane_20 cuboid_beam; do
	sed "s#^include: rig.yaml#include: $T/small_rig.yaml#" "$ROOT/platform/sim/scenes/$s.yaml" > $s.yaml
done
"$FRINGE" calibrate --quiet --reference plane_0.yaml --targets plane_10.yaml=10,plane_20.yaml=20 --out cal.yaml ||
	{ echo "long_run: calibrate failed"; exit 1; }
# Every fault the simulated camera and trigger know, at a few per cent each;
# the seed makes the run reproducible.
cat > faults.yaml <<YAML
%YAML:1.0
---
drop_rate: 0.05
duplicate_rate: 0.05
stale_rate: 0.05
late_rate: 0.03
late_ms: 40
saturate_rate: 0.05
saturate_gain: 6
exposure_drift: 0.0001
trigger_jitter_us: 100
trigger_double_rate: 0.05
YAML
"$FRINGE" stream --quiet --json --scene cuboid_beam.yaml --calib cal.yaml --faults faults.yaml --seed 8 \
	--frames "$FRAMES" --out out --latest > summary.json 2> stderr.txt &
pid=$!
: > rss.txt
while kill -0 $pid 2>/dev/null; do
	awk '/^VmRSS/ {print $2}' /proc/$pid/status 2>/dev/null >> rss.txt
	sleep 0.25
done
wait $pid
rc=$?
fail() { echo "long_run: FAIL: $*"; cat stderr.txt; exit 1; }
[ $rc = 0 ] || fail "stream exited $rc"
# Under AddressSanitizer the allocator's quarantine grows RSS by design; its
# leak check at exit (a non-zero exit above) stands in for the RSS criterion.
asan=0
case "$(ldd "$FRINGE" 2>/dev/null)" in *libasan*) asan=1 ;; esac # (not `| grep -q`: SIGPIPE under pipefail)
/usr/bin/python3 - "$FRAMES" "$GROWTH_KB" "$asan" <<'PY' || exit 1
import json, sys
frames, growth, asan = int(sys.argv[1]), int(sys.argv[2]), sys.argv[3] == '1'
j = json.load(open('summary.json'))
rss = [int(x) for x in open('rss.txt').read().split() if x.strip()]
def fail(m):
    print('long_run: FAIL:', m); sys.exit(1)
if not j.get('ok'):
    fail('summary says not ok: %s' % j)
if j['frames'] != frames:
    fail('%d results for %d frames asked' % (j['frames'], frames))
# Every frame is either decoded (and written: --latest writes each one) or
# reported as without fringes.
if j['written'] + j['no_fringes'] != frames:
    fail('%d written + %d without fringes != %d frames' % (j['written'], j['no_fringes'], frames))
if len(rss) < 4:
    print('long_run: too short to sample memory (%d samples)' % len(rss))
else:
    q = len(rss) // 4
    early, late = max(rss[q:2 * q]), max(rss[-q:])
    print('long_run: %d frames in %.1f s (%.1f fps), %d without fringes, %d stale and %d dropped frames skipped; '
          'RSS %d kB after the first quarter, %d kB at the end, peak %d kB (%d samples)'
          % (frames, j['seconds'], j['fps'], j['no_fringes'], j['stale'], j['dropped'], early, late, max(rss), len(rss)))
    if late - early > growth and not asan:
        fail('memory grew by %d kB (allowed %d)' % (late - early, growth))
    if asan:
        print('long_run: AddressSanitizer build: RSS growth not judged (quarantine); LeakSanitizer checked the exit')
PY
[ -f out/latest/height.png ] || fail "no latest result written"
[ -z "$(find out -name '.*tmp*')" ] || fail "temporary files left in out/"
echo "long_run: ok"
