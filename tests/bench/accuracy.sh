#!/usr/bin/env bash
# The statistical accuracy benchmark (`make bench-accuracy`, not a
# test: it has no pass/fail, it measures). On the harder head
# (tests/bench/hard_rig.yaml: crosstalk, 5 % ambient), as a user would:
# pattern, compensate, calibrate on planes at 10..40 mm, then for the thesis
# scenes and N random scenes (random_scenes.py): fringe sim (frame and truth),
# fringe decode --outputs tiff,phase, fringe eval --phase. Prints per scene and
# for the random set: coverage, mean-abs, gross (> 1 mm), wrong-order rate
# (decoded projector column off the true one by more than half a period),
# the worst pixel, and valid pixels outside the calibration's volume.
#
#   FRINGE=build/x86_64/bin/fringe N=50 SEED=1 OUT=out/bench-accuracy tests/bench/accuracy.sh
# QUICK=1 runs 3 random scenes and no thesis scene (a smoke run). JOBS=2 scenes
# run at once; the set-up and the frames are kept in OUT and reused (remove OUT
# after changing the simulator or the calibration).
set -euo pipefail
fringe=${FRINGE:?set FRINGE to the fringe binary}
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
fringe=$(cd "$(dirname "$fringe")" && pwd)/$(basename "$fringe")
N=${N:-50}
SEED=${SEED:-1}
out=${OUT:-out/bench-accuracy}
THESIS=${THESIS:-"cuboid_beam fan_blade sphere step"}
if [ "${QUICK:-0}" = 1 ]; then N=3; THESIS=; fi
mkdir -p "$out/scenes"
out=$(cd "$out" && pwd)
S=$ROOT/platform/sim/scenes
rig=$ROOT/tests/bench/hard_rig.yaml
say() { printf '== %s\n' "$*" >&2; }

for s in plane_0 plane_10 plane_20 plane_30 plane_40 $THESIS; do
	sed "s#^include: rig.yaml#include: $rig#" "$S/$s.yaml" > "$out/scenes/$s.yaml"
done
/usr/bin/python3 "$ROOT/tests/bench/random_scenes.py" "$out/scenes" "$N" "$SEED" "$rig"

P=$out/scenes
# The set-up (pattern, compensation, calibration) is made once per OUT and
# reused while calib.yaml is there; the scenes' frames (fringe sim) likewise
# while frame.png is there and the scene file is unchanged, so a re-run
# measures the decoder alone. Scenes run JOBS at a time (default 2).
if [ ! -s "$out/calib.yaml" ] || [ ! -s "$out/calib.json" ]; then
	say "pattern, compensation and calibration on the harder head"
	"$fringe" pattern --quiet --out "$out/pattern"
	"$fringe" compensate --quiet --scene "$out/scenes/plane_0.yaml" --pattern "$out/pattern/pattern.yaml" --out "$out/comp"
	"$fringe" calibrate --quiet --reference $P/plane_0.yaml \
		--targets $P/plane_10.yaml=10,$P/plane_20.yaml=20,$P/plane_30.yaml=30,$P/plane_40.yaml=40 \
		--pattern "$out/pattern/pattern.yaml" --profile "$out/comp/profile.yaml" --out "$out/calib.yaml.tmp" \
		--json > "$out/calib.json"
	mv "$out/calib.yaml.tmp" "$out/calib.yaml"
fi
period=$(sed -n 's/^period: *\([0-9.]*\).*/\1/p' "$out/pattern/pattern.yaml" | head -1)
period=${period:-16}

# one scene: name and frame seed; writes $out/NAME/result.json
scene() {
	local sc=$1 seed=$2 d=$out/$1 rc=0
	say "$sc"
	mkdir -p "$d"
	# the frame is kept while its scene and seed are unchanged
	if [ ! -s "$d/truth/frame.png" ] || ! { cat "$P/$sc.yaml"; echo "# seed $seed"; } | cmp -s - "$d/scene.yaml"; then
		rm -rf "$d/truth" "$d/scene.yaml"
		"$fringe" sim --quiet --scene "$P/$sc.yaml" --pattern "$out/comp/pattern.png" --seed "$seed" --out "$d/truth"
		{ cat "$P/$sc.yaml"; echo "# seed $seed"; } > "$d/scene.yaml"
	fi
	"$fringe" decode --quiet --calib "$out/calib.yaml" --out "$d/dec" --outputs tiff,phase "$d/truth/frame.png" \
		2> "$d/decode.err" || rc=$?
	if [ $rc -ne 0 ]; then
		printf '{"scene":"%s","refused":%d,"message":"%s"}\n' "$sc" $rc "$(head -c 200 "$d/decode.err" | tr '"\n' "' ")" \
			> "$d/result.json"
		return 0
	fi
	"$fringe" eval --json --height "$d/dec/height.tiff" --truth "$d/truth" --phase "$d/dec/phase.tiff" \
		--period "$period" > "$d/result.json"
}
export -f scene say
export fringe out P period

names=$THESIS
for ((i = 0; i < N; i++)); do names+=" $(printf 'random_%03d' $i)"; done
seed=100
for sc in $names; do
	seed=$((seed + 1))
	rm -f "$out/$sc/result.json"
	printf '%s %d\n' "$sc" $seed
done | xargs -P "${JOBS:-2}" -n 2 bash -c 'scene "$0" "$1"'
: > "$out/results.jsonl"
for sc in $names; do
	cat "$out/$sc/result.json" >> "$out/results.jsonl"
done

/usr/bin/python3 - "$out" <<'PYEOF'
import json, sys
from PIL import Image
out = sys.argv[1]
cal = json.load(open(out + "/calib.json"))
lo, hi = cal["volume_mm"]
rows = [json.loads(l) for l in open(out + "/results.jsonl") if l.strip()]
def outside(scene):
    try:
        im = Image.open("%s/%s/dec/height.tiff" % (out, scene))
    except OSError:
        return 0
    return sum(1 for v in im.getdata() if v == v and (v < lo or v > hi))
print("\naccuracy on the harder head (volume %.1f .. %.1f mm)" % (lo, hi))
print("%-14s %8s %9s %8s %11s %9s %8s" % ("scene", "coverage", "mean-abs", "gross", "wrong-order", "worst mm", "out-vol"))
agg = dict(valid=0, lit=0, sabs=0.0, gross=0.0, comp=0, wrong=0, worst=0.0, out=0, n=0, refused=0)
for r in rows:
    if "refused" in r:
        print("%-14s refused (exit %d): %s" % (r["scene"], r["refused"], r["message"][:90]))
        if r["scene"].startswith("random"):
            agg["refused"] += 1
        continue
    ov = outside(r["scene"])
    print("%-14s %7.2f%% %9.4f %7.3f%% %10.4f%% %9.2f %8d" % (r["scene"], 100 * r["coverage"], r["mean_abs_mm"],
          100 * r["gross_rate"], 100 * r["wrong_order_rate"], r["max_mm"], ov))
    if r["scene"].startswith("random"):
        agg["n"] += 1
        agg["valid"] += r["valid"]; agg["lit"] += r["lit_seen"]
        agg["sabs"] += r["mean_abs_mm"] * r["valid"]; agg["gross"] += r["gross_rate"] * r["valid"]
        agg["comp"] += r["order_compared"]; agg["wrong"] += r["order_wrong"]
        agg["worst"] = max(agg["worst"], r["max_mm"]); agg["out"] += ov
if agg["n"]:
    print("%-14s %7.2f%% %9.4f %7.3f%% %10.4f%% %9.2f %8d   (%d scenes, %d refused)" % (
        "random set", 100 * agg["valid"] / max(1, agg["lit"]), agg["sabs"] / max(1, agg["valid"]),
        100 * agg["gross"] / max(1, agg["valid"]), 100 * agg["wrong"] / max(1, agg["comp"]), agg["worst"], agg["out"],
        agg["n"], agg["refused"]))
PYEOF
