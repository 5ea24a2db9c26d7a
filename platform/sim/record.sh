#!/usr/bin/env bash
# Makes recorded frames with ground truth for tests/data/ from the shipped
# scenes, with a MANIFEST line per frame (scene, pattern, crop, seed, sha256).
#
#   platform/sim/record.sh FRINGE_BINARY PATTERN_DIR OUT_DIR
#
# PATTERN_DIR holds pattern.png and pattern.yaml from `fringe pattern` (the
# pattern description is copied beside the frames so they can be decoded).
# By default 320 x 240 crops (about 1.3 MB a scene with its float truth);
# FULL=1 writes whole 1280 x 960 frames instead (about 17 MB a scene: the
# three float TIFFs are uncompressed). SEED=N picks the noise seed (default 1).
set -euo pipefail
fringe=${1:?usage: record.sh FRINGE PATTERN_DIR OUT_DIR}
pat=${2:?pattern folder}
out=${3:?output folder}
here=$(cd "$(dirname "$0")" && pwd)
seed=${SEED:-1}
mkdir -p "$out"
cp "$pat/pattern.png" "$pat/pattern.yaml" "$out/"
manifest="$out/MANIFEST"
tmp="$manifest.tmp.$$"
echo "# name scene pattern crop seed sha256(frame.png)" > "$tmp"
record() { # name scene crop
	local name=$1 scene=$2 crop=$3 args=()
	[ "$crop" != full ] && args=(--crop "$crop")
	"$fringe" sim --quiet --scene "$here/scenes/$scene.yaml" --pattern "$out/pattern.png" \
		--out "$out/$name" --seed "$seed" "${args[@]}"
	echo "$name $scene pattern.png $crop $seed $(sha256sum "$out/$name/frame.png" | cut -d' ' -f1)" >> "$tmp"
}
# Crops centred on each scene's object(s); the planes at the centre.
crop() { [ "${FULL:-0}" = 1 ] && echo full || echo "$1"; }
for s in plane_0 plane_10 plane_20 plane_30 plane_40; do record "$s" "$s" "$(crop 480,360,320,240)"; done
record cuboid_beam cuboid_beam "$(crop 80,240,320,240)"
record beam cuboid_beam "$(crop 700,360,320,240)"
record fan_blade fan_blade "$(crop 360,360,320,240)"
record step step "$(crop 560,360,320,240)"
record sphere sphere "$(crop 480,360,320,240)"
record coloured coloured "$(crop 160,120,320,240)"
record gauge_block gauge_block "$(crop 480,360,320,240)"
mv "$tmp" "$manifest"
echo "record.sh: wrote $(($(wc -l < "$manifest") - 1)) frames to $out"
