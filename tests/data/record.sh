#!/usr/bin/env bash
# Makes the recorded frames in tests/data/ from the shipped simulator scenes,
# with their ground truth and tests/data/MANIFEST (one line per file: kind,
# scene, pattern, camera, crop, seed, size, sha256 and the exact command).
# The recipe follows platform/sim/record.sh, but writes formats the core's C
# suite reads without OpenCV (tests/common/pnm.h):
#   crops/NAME.ppm      camera crop, binary PPM (P6, RGB, 8 bit)
#   crops/NAME.col.pfm  true projector column of each crop pixel, PFM (32-bit
#                       float, little-endian; NaN where the projector does not
#                       light the surface seen), OpenCV convention: a decoded
#                       absolute phase Phi (fringes of period P) should equal
#                       (col + 0.5) / P, i.e. col = Phi * P - 0.5
#   frames/NAME.png     a whole frame of the half-resolution camera
#                       (platform/sim/scenes/half/), for `fringe decode` in
#                       tests/e2e/accuracy.sh
#   pattern.txt         the pattern description (fringe pattern's pattern.yaml
#                       as plain "key value" lines)
# All frames are taken under the plain (uncompensated) default pattern, so
# they depend only on the pattern generator and the renderer.
#
#   tests/data/record.sh [FRINGE]            rewrite tests/data/ (run from the repository root)
#   tests/data/record.sh --check [FRINGE]    re-record into a temporary folder and compare
#                                            every file's sha256 with the MANIFEST
# FRINGE defaults to $FRINGE, else build/$(uname -m)/bin/fringe.
set -euo pipefail
check=0
if [ "${1:-}" = --check ]; then check=1; shift; fi
fringe=${1:-${FRINGE:-build/$(uname -m)/bin/fringe}}
[ -x "$fringe" ] || { echo "record.sh: no fringe binary at $fringe (make first, or pass it)" >&2; exit 2; }
cd "$(dirname "$0")/../.."
S=platform/sim/scenes
seed=1
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
if [ $check = 1 ]; then out=$tmp/data; else out=tests/data; fi
mkdir -p "$out/crops" "$out/frames"
rm -f "$out"/crops/*.ppm "$out"/crops/*.pfm "$out"/frames/*.png

conv=$tmp/pnm_convert
# shellcheck disable=SC2046
g++ -std=c++17 -O2 -o "$conv" tests/data/pnm_convert.cpp $(pkg-config --cflags --libs opencv4)

"$fringe" pattern --quiet --width 1024 --height 768 --out "$tmp/pattern"
# pattern.yaml -> "key value" lines (colors flattened, sequence unquoted).
sed -n -e 's/^\(format\|version\|width\|height\|orientation\|period_px\|k\|n\|v_lo\|v_hi\|count\): *\(.*\)$/\1 \2/p' \
	-e 's/^sequence: *"\(.*\)"$/sequence \1/p' "$tmp/pattern/pattern.yaml" > "$out/pattern.txt"
printf 'colors %s\n' "$(sed -n 's/^ *- *\[ *\([0-9]*\), *\([0-9]*\), *\([0-9]*\) *\]$/\1 \2 \3/p' \
	"$tmp/pattern/pattern.yaml" | tr '\n' ' ' | sed 's/ $//')" >> "$out/pattern.txt"
pat_cmd="fringe pattern --width 1024 --height 768 --out PAT (pattern.yaml as key value lines)"

man=$tmp/MANIFEST
cat > "$man" <<HDR
# tests/data/MANIFEST: recorded frames of the simulated head, made by
# tests/data/record.sh (see there for the formats). Every scene includes
# platform/sim/scenes/rig.yaml (thesis-like rig: gamma 2.2, crosstalk 0.10-0.15,
# ambient 2 %, read noise 2 DN, blur 0.7 px; camera 1280x960, or 640x480 for
# the half/ scenes) unchanged. Pattern: the default De Bruijn pattern (k 3,
# n 4, period 16 px, 1024x768), uncompensated, in pattern.txt. The C suite
# tests/check_recorded.c reads the crop lines (the first crop is the reference
# plane it measures the period and the hue centres on).
# Fields: file kind scene pattern camera crop(x,y,w,h|full) seed bytes sha256 command
HDR
entry() { # file kind scene camera crop command
	local f=$1
	printf '%s %s %s pattern.txt %s %s %s %s %s %s\n' "$f" "$2" "$3" "$4" "$5" "$seed" \
		"$(stat -c %s "$out/$f")" "$(sha256sum "$out/$f" | cut -d' ' -f1)" "$6" >> "$man"
}
entry pattern.txt pattern - - - "$pat_cmd"

crop() { # name scene x,y,w,h
	local name=$1 scene=$2 c=$3 d=$tmp/$1
	local cmd="fringe sim --scene $S/$scene.yaml --pattern PAT/pattern.png --seed $seed --crop $c --out D"
	"$fringe" sim --quiet --scene "$S/$scene.yaml" --pattern "$tmp/pattern/pattern.png" --seed "$seed" \
		--crop "$c" --out "$d"
	"$conv" "$d/frame.png" "$out/crops/$name.ppm"
	"$conv" "$d/proj_col.tiff" "$out/crops/$name.col.pfm"
	entry "crops/$name.ppm" frame "$scene" 1280x960 "$c" "$cmd; pnm_convert D/frame.png crops/$name.ppm"
	entry "crops/$name.col.pfm" col "$scene" 1280x960 "$c" "$cmd; pnm_convert D/proj_col.tiff crops/$name.col.pfm"
}
# 256 x 96 crops (camera px of the 1280 x 960 frame). The reference plane first.
crop plane_0 plane_0 384,432,256,96          # centre of the view
crop plane_20 plane_20 1024,864,256,96       # bottom-right corner (lens distortion, perspective)
crop plane_40 plane_40 0,0,256,96            # top-left corner
crop cuboid cuboid_beam 300,400,256,96       # cuboid top, its projector shadow, the plane
crop beam cuboid_beam 700,432,256,96         # both slopes of the triangular beam
crop fan_blade fan_blade 350,600,256,96      # the twisted blade and the plane beside it
crop step step 200,432,256,96                # plane, the depth jump up to the 80 mm step's top
crop step_shadow step 830,432,256,96         # the step's top, its dark face and projector shadow, the plane
crop sphere sphere 200,340,256,96            # the sphere's left limb on the plane
crop coloured coloured 420,200,256,96        # red block, plane, green block
crop gauge_block gauge_block 384,432,256,96  # the 25 mm gauge block

full() { # name scene (a half/ scene)
	local name=$1 scene=$2 d=$tmp/$1
	"$fringe" sim --quiet --scene "$S/half/$scene.yaml" --pattern "$tmp/pattern/pattern.png" --seed "$seed" \
		--out "$d"
	cp "$d/frame.png" "$out/frames/$name.png"
	entry "frames/$name.png" full "half/$scene" 640x480 full \
		"fringe sim --scene $S/half/$scene.yaml --pattern PAT/pattern.png --seed $seed --out D; cp D/frame.png frames/$name.png"
}
full cuboid_beam_half cuboid_beam

if [ $check = 1 ]; then
	# Compare the files and sizes; the commands name the binary given.
	if diff <(grep -v '^#' tests/data/MANIFEST | cut -d' ' -f1-9) <(grep -v '^#' "$man" | cut -d' ' -f1-9); then
		echo "record.sh --check: $(grep -vc '^#' "$man") files re-recorded bit for bit"
	else
		echo "record.sh --check: the recorded data differs from what the tree makes now (above); run tests/data/record.sh" >&2
		exit 1
	fi
else
	mv "$man" "$out/MANIFEST"
	echo "record.sh: wrote $(grep -vc '^#' "$out/MANIFEST") files to $out ($(du -sh --exclude='*.sh' --exclude='*.cpp' "$out" | cut -f1))"
fi
