#!/usr/bin/env bash
# Bad-input matrix for the fringe command. Every row feeds one kind
# of bad input and asserts the exit code (README.md table), a fragment of the
# error message, and that the output folder holds no partial or temporary
# file. Runs on a low-resolution variant of the shipped rig (camera 128 x 32)
# so the whole table takes well under a minute.
#
#   FRINGE=build/x86_64/bin/fringe BUILD=build/x86_64 bash tests/e2e/bad_input.sh
set -uo pipefail
FRINGE=${FRINGE:?set FRINGE to the fringe binary}
BUILD=${BUILD:?set BUILD to the build folder}
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
PY=/usr/bin/python3
T=$(mktemp -d "${TMPDIR:-/tmp}/fringe-badinput.XXXXXX")
trap 'rm -rf "$T"' EXIT
cd "$T"
pass=0 fail=0 rows=0 gaps=0

die() { echo "bad_input: setup failed: $*"; exit 1; }

# ---- fixtures ---------------------------------------------------------------
# The rig with a 128 x 32 camera (same optics, narrower view), its scenes.
cat > small_rig.yaml <<YAML
%YAML:1.0
---
include: $ROOT/platform/sim/scenes/rig.yaml
camera: { width: 128, height: 32, fx: 2000, cx: 63.5, cy: 15.5, look_at: [8, 66, 0] }
YAML
sed 's/width: 128, height: 32, fx: 2000, cx: 63.5, cy: 15.5/width: 96, height: 24, fx: 1500, cx: 47.5, cy: 11.5/' small_rig.yaml > other_rig.yaml
for s in plane_0 plane_10 plane_20 cuboid_beam tilted_plane; do
	sed "s#^include: rig.yaml#include: $T/small_rig.yaml#" "$ROOT/platform/sim/scenes/$s.yaml" > $s.yaml
	sed "s#^include: rig.yaml#include: $T/other_rig.yaml#" "$ROOT/platform/sim/scenes/$s.yaml" > other_$s.yaml
done
printf '%%YAML:1.0\n---\ninclude: %s/cuboid_beam.yaml\nradiometry: { gain: 12 }\n' "$T" > saturated.yaml
"$FRINGE" calibrate --quiet --reference plane_0.yaml --targets plane_10.yaml=10,plane_20.yaml=20 \
	--out cal.yaml || die "calibrate"
"$FRINGE" calibrate --quiet --reference plane_0.yaml --targets plane_10.yaml=10,plane_20.yaml=20 \
	--volume -5,5 --out cal_thin.yaml || die "calibrate (thin volume)"
"$FRINGE" calibrate --quiet --reference other_plane_0.yaml --targets other_plane_10.yaml=10 \
	--out cal_other_size.yaml || die "calibrate (other size)"
"$FRINGE" pattern --quiet --out pat || die "pattern"
"$FRINGE" pattern --quiet --period 20 --out pat12 || die "pattern 12"
"$FRINGE" pattern --quiet --k 4 --n 3 --out patk4 || die "pattern k4"
"$FRINGE" sim --quiet --scene cuboid_beam.yaml --pattern pat/pattern.png --out good || die "sim"
"$FRINGE" sim --quiet --scene cuboid_beam.yaml --pattern pat12/pattern.png --out other12 || die "sim 12"
"$FRINGE" sim --quiet --scene cuboid_beam.yaml --pattern patk4/pattern.png --out otherk4 || die "sim k4"
"$FRINGE" sim --quiet --scene tilted_plane.yaml --pattern pat/pattern.png --out tilted || die "sim tilted"
"$FRINGE" sim --quiet --scene saturated.yaml --pattern pat/pattern.png --out sat || die "sim saturated"
"$FRINGE" sim --quiet --scene "$ROOT/platform/sim/scenes/cuboid_beam.yaml" --pattern pat/pattern.png \
	--crop 0,0,256,64 --out bigger || die "sim bigger"

# PNG writer for synthetic frames (no OpenCV in Debian's python here).
$PY - "$T" <<'PYEOF' || die "synthetic frames"
import sys, zlib, struct, random
T = sys.argv[1]
def png(path, w, h, ctype, depth, pixel):
    ch = {0: 1, 2: 3, 6: 4}[ctype]
    raw = bytearray()
    for y in range(h):
        raw.append(0)
        for x in range(w):
            for v in pixel(x, y)[:ch]:
                raw += struct.pack('>H', v) if depth == 16 else bytes([v])
    def chunk(t, d):
        return struct.pack('>I', len(d)) + t + d + struct.pack('>I', zlib.crc32(t + d) & 0xffffffff)
    out = b'\x89PNG\r\n\x1a\n' + chunk(b'IHDR', struct.pack('>IIBBBBB', w, h, depth, ctype, 0, 0, 0))
    out += chunk(b'IDAT', zlib.compress(bytes(raw))) + chunk(b'IEND', b'')
    open(path, 'wb').write(out)
W, H = 128, 32
random.seed(8)
png(f'{T}/black.png', W, H, 2, 8, lambda x, y: (0, 0, 0))
png(f'{T}/white.png', W, H, 2, 8, lambda x, y: (255, 255, 255))
png(f'{T}/grey.png', W, H, 0, 8, lambda x, y: (x * 2,))
png(f'{T}/rgba.png', W, H, 6, 8, lambda x, y: (x * 2, 40, 200, 255))
png(f'{T}/rgb16.png', W, H, 2, 16, lambda x, y: (x * 500, 9000, 30000))
png(f'{T}/noise.png', W, H, 2, 8, lambda x, y: tuple(random.randrange(256) for _ in range(3)))
png(f'{T}/smallsize.png', 64, 16, 2, 8, lambda x, y: (x * 4, 0, 0))
# fringe-less: smooth colour ramps, no periodic structure
png(f'{T}/nofringe.png', W, H, 2, 8, lambda x, y: (60 + x, 90, 200 - x))
# headers announcing 9 x 10^8 pixels (under OpenCV's own 2^30 limit) in a few bytes: refused
# from the header, before a decoder sizes its buffers by it
def be16(v): return struct.pack('>H', v)
open(f'{T}/huge.jpg', 'wb').write(b'\xff\xd8' + b'\xff\xe0' + be16(16) + b'JFIF\0\1\1\0\0\1\0\1\0\0'
    + b'\xff\xc0' + be16(17) + b'\x08' + be16(30000) + be16(30000) + b'\x03\x01\x22\0\x02\x11\x01\x03\x11\x01'
    + b'\xff\xd9')
open(f'{T}/huge.tiff', 'wb').write(b'II*\0' + struct.pack('<I', 8) + struct.pack('<H', 2)
    + struct.pack('<HHII', 256, 4, 1, 30000) + struct.pack('<HHII', 257, 4, 1, 30000) + struct.pack('<I', 0))
open(f'{T}/huge.ppm', 'wb').write(b'P6\n# a comment\n30000 30000\n255\n' + bytes(64))
open(f'{T}/image.bmp', 'wb').write(b'BM' + bytes(60))
# a white projector image: the scene lit without fringes
png(f'{T}/flat_pattern.png', 1024, 768, 2, 8, lambda x, y: (255, 255, 255))
PYEOF
"$FRINGE" sim --quiet --scene cuboid_beam.yaml --pattern flat_pattern.png --out unlit || die "sim flat"
cp good/frame.png good.png
# Frames of the right period that are not the pattern's: red and blue swapped
# (a BGR frame read as RGB), the pattern mirrored (rear projection).
$PY - <<'PYEOF' || die "swapped and mirrored"
from PIL import Image, ImageOps
r, g, b = Image.open('good.png').convert('RGB').split()
Image.merge('RGB', (b, g, r)).save('swapped.png')
ImageOps.mirror(Image.open('pat/pattern.png').convert('RGB')).save('mirrored_pattern.png')
# Frames that do not fit the calibrated head: flipped top to bottom (a mirror,
# a camera the other way up), scaled by 5 % (another lens or distance), turned
# by 90 degrees (and resized to the camera's size), the pattern image itself.
im = Image.open('good.png').convert('RGB')
w, h = im.size
ImageOps.flip(im).save('flipped.png')
big = im.resize((round(w * 1.05), round(h * 1.05)), Image.BICUBIC)
big.crop(((big.size[0] - w) // 2, (big.size[1] - h) // 2, (big.size[0] - w) // 2 + w, (big.size[1] - h) // 2 + h)).save('scaled5.png')
im.rotate(90, expand=True).resize((w, h), Image.BICUBIC).save('rotated90.png')
Image.open('pat/pattern.png').convert('RGB').resize((w, h), Image.BICUBIC).save('pattern_as_frame.png')
# (on this narrow camera, resized whole its fringes are 2 px apart; cut to the
# camera's fringe spacing, 10.8 px, it decodes)
Image.open('pat/pattern.png').convert('RGB').crop((417, 300, 607, 340)).resize((w, h), Image.BICUBIC).save('pattern_cut.png')
PYEOF
"$FRINGE" sim --quiet --scene cuboid_beam.yaml --pattern mirrored_pattern.png --out mirrored || die "sim mirrored"
head -c 2000 good.png > truncated.png
: > empty.png
$PY -c "import sys; b=bytearray(open('good.png','rb').read()); b[len(b)//2:len(b)//2+64]=bytes(64); open('corrupt.png','wb').write(b)"
printf 'P6\n128 32\n255\n' > truncated.ppm; head -c 100 /dev/urandom >> truncated.ppm
echo "not an image at all" > text.png
head -c 4000 /dev/urandom > random.jpg

# Calibration variants.
head -c 6000 cal.yaml > cal_truncated.yaml
sed 's/^version: [0-9]*$/version: 99/' cal.yaml > cal_version.yaml
sed 's/^checksum: .*/checksum: 0123456789abcdef/' cal.yaml > cal_checksum.yaml
sed '0,/geometric: \[ [^,]*,/s//geometric: [ .nan,/' cal.yaml > cal_nan.yaml
sed '0,/geometric: \[ [^,]*,/s//geometric: [ .inf,/' cal.yaml > cal_inf.yaml
sed 's/^period_q16: .*/period_q16: 0./' cal.yaml > cal_period0.yaml
sed 's/^format: .*/format: something-else/' cal.yaml > cal_format.yaml
cp good.png cal_is_image.yaml
# Larger than its 128 x 32 camera allows (32 bytes per pixel + 4 MiB).
{ cat cal.yaml; head -c 5000000 /dev/zero | tr '\0' '#'; } > cal_too_large.yaml
grep -q '\.nan' cal_nan.yaml && grep -q '\.inf' cal_inf.yaml || die "cal NaN/inf variants"
# The compact form of cal.yaml (docs/FORMATS.md, "Calibration file") and its damaged variants.
"$FRINGE" calibrate --quiet --convert cal.yaml --out cal.fcal || die "calibrate --convert"
$PY - <<'PYEOF' || die "compact variants"
import struct, zlib
b = open('cal.fcal', 'rb').read()
head = struct.unpack_from('<I', b, 13)[0]
def block(k):  # offset of map block k: name 8, cols 4, rows 4, coding 4, length 8, CRC-32 8, data
    at = 17 + head
    for _ in range(k):
        at += 36 + struct.unpack_from('<Q', b, at + 20)[0]
    return at
def put(name, data):
    open(name, 'wb').write(bytes(data))
put('fcal_truncated.fcal', b[:block(1) + 40])
t = bytearray(b); p = b.index(b'phase_error_percent: ') + 21; t[p] = ord('2') if t[p] == ord('1') else ord('1')
put('fcal_header_byte.fcal', t)
t = bytearray(b); t[block(1) + 36 + 5] ^= 0x40; put('fcal_map_byte.fcal', t)
t = bytearray(b); struct.pack_into('<I', t, block(2) + 8, 129); put('fcal_dimension.fcal', t)
t = bytearray(b); struct.pack_into('<Q', t, block(0) + 20, 1 << 60); put('fcal_map_size.fcal', t)
t = bytearray(b); struct.pack_into('<I', t, 13, 0xfffffff0); put('fcal_header_size.fcal', t)
t = bytearray(b); struct.pack_into('<I', t, 9, 7); put('fcal_layout.fcal', t)
# A bomb: map s_q30 replaced by a stream that inflates to 64 times the camera's
# size, its own checksum made to fit: refused by the header's checksum, before
# anything is inflated (check_calib tests the inflate bound itself).
bomb = zlib.compress(bytes(64 * 4 * 128 * 32))
h = bytearray(b[block(1):block(1) + 36]); struct.pack_into('<Q', h, 20, len(bomb))
struct.pack_into('<Q', h, 28, zlib.crc32(bytes(h[:28]) + bomb))
put('fcal_bomb.fcal', b[:block(1)] + bytes(h) + bomb + b[block(2):])
PYEOF
{ cat cal.fcal; head -c 5000000 /dev/zero; } > fcal_too_large.fcal
mkfifo fcal_fifo.fcal

# Output destinations.
echo "I am a file" > regular_file

# ---- the table ---------------------------------------------------------------
# row NAME CODE FRAGMENT OUTDIR -- COMMAND...
#   CODE: expected exit code; FRAGMENT: grep -i -F on stderr ("" = any);
#   OUTDIR: the folder the command writes into ("-" = none): after a failure
#   it must not exist or be empty; after success it must hold files and no
#   temporary file either way.
row() {
	local name=$1 code=$2 frag=$3 out=$4
	shift 5
	rows=$((rows + 1))
	local rc=0
	"$@" > "row.out" 2> "row.err" || rc=$?
	local why=""
	[ "$rc" = "$code" ] || why="exit $rc, expected $code"
	if [ -z "$why" ] && [ -n "$frag" ] && ! grep -qiF -- "$frag" row.err; then why="message lacks '$frag'"; fi
	if [ -z "$why" ] && [ "$out" != "-" ]; then
		if [ -n "$(find "$out" -name '.*tmp*' 2>/dev/null)" ]; then why="temporary file left in $out"; fi
		if [ -z "$why" ] && [ "$code" != 0 ] && [ -n "$(ls -A "$out" 2>/dev/null)" ]; then
			why="partial output in $out: $(ls -A "$out" | tr '\n' ' ')"; fi
		if [ -z "$why" ] && [ "$code" = 0 ] && [ -z "$(ls -A "$out" 2>/dev/null)" ]; then why="no output in $out"; fi
	fi
	if [ -n "$why" ] && [ "${name#gap:}" != "$name" ]; then
		gaps=$((gaps + 1))
		printf '  GAP   %-34s %s (known, not counted as a failure)\n' "$name" "$why"
	elif [ -z "$why" ]; then
		pass=$((pass + 1))
		printf '  ok    %-34s exit %-3s %s\n' "$name" "$rc" "$(head -c 90 row.err | tr '\n' ' ')"
	else
		fail=$((fail + 1))
		printf '  FAIL  %-34s %s\n        stderr: %s\n' "$name" "$why" "$(head -c 300 row.err | tr '\n' ' ')"
	fi
}
D() { echo "$T/out/$1"; }
dec() { local o=$1; shift; "$FRINGE" decode --calib cal.yaml --out "$(D "$o")" "$@"; }

echo "bad_input: images (decode)"
row good-frame                0 ""                 "$(D good)" -- dec good good.png
row empty-image               4 "empty"            "$(D empty)" -- dec empty empty.png
row truncated-png             4 "truncated"        "$(D trunc)" -- dec trunc truncated.png
row truncated-ppm             4 ""                 "$(D truncppm)" -- dec truncppm truncated.ppm
row corrupt-png               4 "corrupt"          "$(D corrupt)" -- dec corrupt corrupt.png
row text-as-png               4 "not a readable"   "$(D text)" -- dec text text.png
row random-bytes-jpg          4 ""                 "$(D rnd)" -- dec rnd random.jpg
row missing-image             3 "no such"          "$(D missing)" -- dec missing nothere.png
row huge-jpeg-header          4 "larger than any"  "$(D hj)" -- dec hj huge.jpg
row huge-tiff-header          4 "larger than any"  "$(D ht)" -- dec ht huge.tiff
row huge-ppm-header           4 "larger than any"  "$(D hp)" -- dec hp huge.ppm
row unsupported-format-bmp    4 "frames are PNG"   "$(D bmp)" -- dec bmp image.bmp
row wrong-size-smaller        4 "expects"            "$(D small)" -- dec small smallsize.png
row wrong-size-larger         4 "expects"            "$(D big)" -- dec big bigger/frame.png
row grey-image                4 "channel"          "$(D grey)" -- dec grey grey.png
row rgba-image                4 "channel"          "$(D rgba)" -- dec rgba rgba.png
row 16-bit-image              4 "16-bit"           "$(D rgb16)" -- dec rgb16 rgb16.png
row all-black                 5 "no pixel"         "$(D black)" -- dec black black.png
row all-white                 5 "no pixel"         "$(D white)" -- dec white white.png
row saturated                 5 "no pixel"         "$(D sat)" -- dec sat sat/frame.png
row fringe-less-ramp          5 "no pixel"         "$(D nofr)" -- dec nofr nofringe.png
row fringe-less-lit           5 "no pixel"         "$(D unlit)" -- dec unlit unlit/frame.png
row noise-only                5 "no pixel"         "$(D noise)" -- dec noise noise.png
row other-pattern-period      5 "another pattern"       "$(D o12)" -- dec o12 other12/frame.png
row other-pattern-k4n3        5 "colour sequence"  "$(D ok4)" -- dec ok4 otherk4/frame.png
row red-blue-swapped          5 "colour sequence"  "$(D swap)" -- dec swap swapped.png
row mirrored-pattern          5 "colour sequence"  "$(D mirr)" -- dec mirr mirrored/frame.png
row rotated-90                5 "no pixel"         "$(D rot)" -- dec rot rotated90.png
row outside-volume            5 "measurement volume" "$(D vol)" -- "$FRINGE" decode --calib cal_thin.yaml \
	--out "$(D vol)" good.png
row pattern-as-frame          5 ""                 "$(D paf)" -- dec paf pattern_as_frame.png
# A genuine frame whose fringes are 10 % wider than calibrated (the period
# check refused it as another pattern).
row tilted-plane-35-degrees   0 ""                 "$(D tilt)" -- dec tilt tilted/frame.png
# Not caught: each is the phase of the scene on a plane tilted by a few
# degrees (docs/method.md 8.1), inside the volume.
row gap:flipped-top-bottom    5 ""                 "$(D flip)" -- dec flip flipped.png
row gap:scaled-5-percent      5 ""                 "$(D sc5)" -- dec sc5 scaled5.png
row gap:pattern-at-camera-spacing 5 ""             "$(D pac)" -- dec pac pattern_cut.png
row keep-going-mixed          4 "1 of 2"           "-" -- dec mixed --keep-going good.png empty.png
row simd-unknown-path         2 "expected auto, c" "$(D simd0)" -- env FRINGE_SIMD=sse9 "$FRINGE" decode \
	--calib cal.yaml --out "$(D simd0)" good.png
row simd-c-path               0 ""                 "$(D simd1)" -- env FRINGE_SIMD=c "$FRINGE" decode \
	--calib cal.yaml --out "$(D simd1)" good.png

echo "bad_input: calibration files"
cfile() { local o=$1 c=$2; shift 2; "$FRINGE" decode --calib "$c" --out "$(D "$o")" good.png; }
row calib-missing             3 "cannot open"      "$(D c0)" -- cfile c0 nothere.yaml
row calib-truncated           6 "truncated"        "$(D c1)" -- cfile c1 cal_truncated.yaml
row calib-other-version       6 "version 99"       "$(D c2)" -- cfile c2 cal_version.yaml
row calib-bad-checksum        6 "checksum"         "$(D c3)" -- cfile c3 cal_checksum.yaml
row calib-nan                 6 "checksum"          "$(D c4)" -- cfile c4 cal_nan.yaml
row calib-inf                 6 "checksum"          "$(D c5)" -- cfile c5 cal_inf.yaml
row calib-period-zero         6 ""                 "$(D c6)" -- cfile c6 cal_period0.yaml
row calib-other-format        6 "not a fringe calibration" "$(D c7)" -- cfile c7 cal_format.yaml
row calib-is-an-image         6 ""                 "$(D c8)" -- cfile c8 cal_is_image.yaml
row calib-too-large-for-camera 6 "too large"        "$(D c12)" -- cfile c12 cal_too_large.yaml
row calib-is-a-folder         6 ""                 "$(D c9)" -- cfile c9 "$T"
row calib-compact-good        0 ""                 "$(D f0)" -- cfile f0 cal.fcal
row calib-compact-truncated   6 "truncated"        "$(D f1)" -- cfile f1 fcal_truncated.fcal
row calib-compact-header-byte 6 "checksum mismatch (file says" "$(D f2)" -- cfile f2 fcal_header_byte.fcal
row calib-compact-map-byte    6 "checksum mismatch in map s_q30" "$(D f3)" -- cfile f3 fcal_map_byte.fcal
row calib-compact-dimension   6 "wrong size: map m_um is 129x32" "$(D f4)" -- cfile f4 fcal_dimension.fcal
row calib-compact-map-size    6 "map ref_q16 claims 1152921504606846976 bytes" "$(D f5)" -- cfile f5 fcal_map_size.fcal
row calib-compact-header-size 6 "its header claims 4294967280 bytes" "$(D f6)" -- cfile f6 fcal_header_size.fcal
row calib-compact-layout      6 "layout 7"         "$(D f7)" -- cfile f7 fcal_layout.fcal
row calib-compact-bomb        6 "checksum mismatch (file says" "$(D f8)" -- cfile f8 fcal_bomb.fcal
row calib-compact-too-large   6 "too large"        "$(D f9)" -- cfile f9 fcal_too_large.fcal
row calib-compact-fifo        6 "FIFO"             "$(D f10)" -- timeout 20 "$FRINGE" decode --calib fcal_fifo.fcal \
	--out "$(D f10)" good.png
row calib-compact-to-yaml     6 "cannot be written as YAML" "-" -- "$FRINGE" calibrate --convert cal.fcal --out back.yaml
row calib-convert-no-out      2 "--out"            "-" -- "$FRINGE" calibrate --convert cal.yaml
row calib-other-camera-decode 4 "expects"            "$(D c10)" -- cfile c10 cal_other_size.yaml
row calib-other-camera-scan   6 "camera"           "$(D c11)" -- "$FRINGE" scan --scene cuboid_beam.yaml \
	--calib cal_other_size.yaml --out "$(D c11)"

echo "bad_input: camera calibration and camera files"
# OpenCV camera YAML with one value spoiled at a time (fx, R, t, a matrix shape).
camfile() { # name K R t
	printf '%%YAML:1.0\n---\nimage_width: 128\nimage_height: 32\n' > "$1"
	printf 'camera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: [%s]\n' "$2" >> "$1"
	printf 'distortion_coefficients: !!opencv-matrix\n   rows: 1\n   cols: 5\n   dt: d\n   data: [0, 0, 0, 0, 0]\n' >> "$1"
	printf 'plane_R: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: [%s]\n' "$3" >> "$1"
	printf 'plane_t: !!opencv-matrix\n   rows: 3\n   cols: 1\n   dt: d\n   data: [%s]\n' "$4" >> "$1"
}
K="2000, 0, 63.5, 0, 2000, 15.5, 0, 0, 1" R="1, 0, 0, 0, -1, 0, 0, 0, -1" t="0, 0, 600"
camfile cam_fx0.yaml "0, 0, 63.5, 0, 2000, 15.5, 0, 0, 1" "$R" "$t"
camfile cam_r0.yaml "$K" "0, 0, 0, 0, 0, 0, 0, 0, 0" "$t"
camfile cam_below.yaml "$K" "$R" "0, 0, -600"
camfile cam_shape.yaml "2000, 0, 63.5, 0, 2000, 15.5" "$R" "$t"
camfile cam_other_size.yaml "$K" "$R" "$t"
sed -i 's/image_width: 128/image_width: 640/' cam_other_size.yaml
calcam() { local o=$1 f=$2; "$FRINGE" calibrate --reference plane_0.yaml --targets plane_10.yaml=10 --camera "$f" \
	--out "$(D "$o")/cal.yaml"; }
row camera-file-fx-zero       6 "focal length"     "$(D k1)" -- calcam k1 cam_fx0.yaml
row camera-file-r-zero        6 "not a rotation"   "$(D k2)" -- calcam k2 cam_r0.yaml
row camera-file-below-plane   6 "not above the plane" "$(D k3)" -- calcam k3 cam_below.yaml
row camera-file-matrix-shape  4 "camera_matrix must be a 3 x 3" "$(D k4)" -- calcam k4 cam_shape.yaml
row camera-file-other-size    6 "128x32"           "$(D k5)" -- calcam k5 cam_other_size.yaml
row camera-file-missing       3 "nothere.yaml"     "$(D k6)" -- calcam k6 nothere.yaml
row calibrate-camera-no-board 6 "good/frame.png: no 9 x 6 chessboard" "$(D k7)" -- "$FRINGE" calibrate-camera \
	--views good/frame.png,good/frame.png,good/frame.png,good/frame.png,good/frame.png --plane good/frame.png \
	--out "$(D k7)/camera.yaml"
row calibrate-camera-size     2 "board-size"       "$(D k8)" -- "$FRINGE" calibrate-camera --views good/frame.png \
	--plane good/frame.png --board-size 9x9 --out "$(D k8)/camera.yaml"
row calibrate-camera-skip-all 6 "0 views with the board" "$(D k9)" -- "$FRINGE" calibrate-camera --skip-bad \
	--views black.png,noise.png,good/frame.png --plane good/frame.png --out "$(D k9)/camera.yaml"
# A calibration from recorded frames and no camera: heights, no cloud, a warning.
"$FRINGE" sim --quiet --scene plane_0.yaml --pattern pat/pattern.png --out f0 || die "sim plane_0"
"$FRINGE" sim --quiet --scene plane_10.yaml --pattern pat/pattern.png --out f10 || die "sim plane_10"
"$FRINGE" sim --quiet --scene plane_20.yaml --pattern pat/pattern.png --out f20 || die "sim plane_20"
"$FRINGE" calibrate --quiet --reference f0/frame.png --targets f10/frame.png=10,f20/frame.png=20 --pattern pat/pattern.yaml \
	--out cal_nocam.yaml || die "calibrate without a camera"
row no-camera-heights-only    0 "no camera model: heights only" "$(D k10)" -- "$FRINGE" decode --calib cal_nocam.yaml \
	--out "$(D k10)" good/frame.png
if [ -e "$(D k10)/cloud.ply" ] || [ ! -e "$(D k10)/height.tiff" ]; then
	fail=$((fail + 1)); echo "  FAIL  no-camera-heights-only: cloud.ply written or height.tiff missing"; fi
"$FRINGE" decode --quiet --json --calib cal_nocam.yaml --out "$(D k11)" good/frame.png > nocam.json 2>/dev/null
grep -q '"warnings":\["no camera model: heights only (run fringe calibrate-camera)"\]' nocam.json || {
	fail=$((fail + 1)); echo "  FAIL  no-camera-json: no warnings list in $(cat nocam.json)"; }
# The projector's board views: none without a camera, a view without the board, a malformed pair.
row projector-no-camera       6 "needs the camera model" "$(D k12)" -- "$FRINGE" calibrate --reference f0/frame.png \
	--targets f10/frame.png=10 --pattern pat/pattern.yaml --projector-views good/frame.png+good/frame.png \
	--out "$(D k12)/cal.yaml"
row projector-view-no-board   6 "plane_20.yaml: no 9 x 6 chessboard" "$(D k13)" -- "$FRINGE" calibrate \
	--reference plane_0.yaml --targets plane_10.yaml=10 --projector-views plane_20.yaml --out "$(D k13)/cal.yaml"
row projector-view-pair       2 "LIT+PATTERN"      "$(D k14)" -- "$FRINGE" calibrate --reference plane_0.yaml \
	--targets plane_10.yaml=10 --projector-views good/frame.png+notes.txt --out "$(D k14)/cal.yaml"

echo "bad_input: absurd parameters"
row pattern-period-zero       2 "period"           "$(D p1)" -- "$FRINGE" pattern --period 0 --out "$(D p1)"
row pattern-period-negative   2 "period"           "$(D p2)" -- "$FRINGE" pattern --period -16 --out "$(D p2)"
row pattern-period-too-large  2 "--period"          "$(D p3)" -- "$FRINGE" pattern --width 64 --period 100 --out "$(D p3)"
row pattern-period-malformed  2 "period"           "$(D p4)" -- "$FRINGE" pattern --period 16px --out "$(D p4)"
row pattern-period-overflow   2 "period"           "$(D p5)" -- "$FRINGE" pattern --period 1e999 --out "$(D p5)"
row pattern-width-zero        2 "width"            "$(D p6)" -- "$FRINGE" pattern --width 0 --out "$(D p6)"
row pattern-width-negative    2 "width"            "$(D p7)" -- "$FRINGE" pattern --width -1024 --out "$(D p7)"
row pattern-height-huge       2 "height"           "$(D p8)" -- "$FRINGE" pattern --height 99999999999 --out "$(D p8)"
row pattern-k-1               2 "k"                "$(D p9)" -- "$FRINGE" pattern --k 1 --out "$(D p9)"
row pattern-k-7               2 "k"                "$(D p10)" -- "$FRINGE" pattern --k 7 --out "$(D p10)"
row pattern-n-1               2 "n"                "$(D p11)" -- "$FRINGE" pattern --n 1 --out "$(D p11)"
row pattern-n-6               2 "n"                "$(D p12)" -- "$FRINGE" pattern --n 6 --out "$(D p12)"
row pattern-too-many-fringes  2 ""                 "$(D p13)" -- "$FRINGE" pattern --k 2 --n 2 --out "$(D p13)"
row pattern-vlo-above-vhi     2 ""                 "$(D p14)" -- "$FRINGE" pattern --v-lo 200 --v-hi 100 --out "$(D p14)"
row pattern-orientation       2 "orientation"      "$(D p15)" -- "$FRINGE" pattern --orientation diagonal --out "$(D p15)"
row unknown-option            2 "--frobnicate"     "$(D p16)" -- "$FRINGE" pattern --frobnicate --out "$(D p16)"
row unknown-command           2 ""                 "-" -- "$FRINGE" frobnicate
row decode-no-out             2 "--out"            "-" -- "$FRINGE" decode --calib cal.yaml good.png
row decode-no-frames          2 "no frames"        "$(D p17)" -- "$FRINGE" decode --calib cal.yaml --out "$(D p17)"
row decode-threads-negative   2 "threads"          "$(D p18)" -- dec p18 --threads -2 good.png
row stream-frames-negative    2 "frames"           "$(D p19)" -- "$FRINGE" stream --scene cuboid_beam.yaml \
	--calib cal.yaml --frames -5 --out "$(D p19)"
row stream-every-zero         2 "every"            "$(D p20)" -- "$FRINGE" stream --scene cuboid_beam.yaml \
	--calib cal.yaml --frames 2 --every 0 --out "$(D p20)"
row calibrate-scale-absurd    2 "camera-scale"     "$(D p21)" -- "$FRINGE" calibrate --reference plane_0.yaml \
	--camera-scale 7 --out "$(D p21)/cal.yaml"
row calibrate-volume-malformed 2 "--volume"        "$(D p26)" -- "$FRINGE" calibrate --reference plane_0.yaml \
	--targets plane_10.yaml=10 --volume 5,-5 --out "$(D p26)/cal.yaml"
row calibrate-strict-gamma    6 "phase error"      "$(D p27)" -- "$FRINGE" calibrate --reference plane_0.yaml \
	--targets plane_10.yaml=10 --strict --out "$(D p27)/cal.yaml"
row calibrate-target-height0  2 "height"           "$(D p22)" -- "$FRINGE" calibrate --reference plane_0.yaml \
	--targets plane_10.yaml=0 --out "$(D p22)/cal.yaml"
row scan-seed-malformed       2 "seed"             "$(D p23)" -- "$FRINGE" scan --scene cuboid_beam.yaml \
	--calib cal.yaml --seed 12abc --out "$(D p23)"
row scan-missing-scene        3 ""                 "$(D p24)" -- "$FRINGE" scan --scene nothere.yaml \
	--calib cal.yaml --out "$(D p24)"
row scan-board-unknown        2 "board"            "$(D p25)" -- "$FRINGE" scan --board toaster \
	--calib cal.yaml --out "$(D p25)"

echo "bad_input: output destinations"
row out-missing-parents       0 ""                 "$T/new/a/b/c" -- "$FRINGE" decode --calib cal.yaml \
	--out "$T/new/a/b/c" good.png
row out-under-a-file          10 ""                "-" -- "$FRINGE" decode --calib cal.yaml \
	--out "$T/regular_file/sub" good.png
row out-is-a-file             10 ""                "-" -- "$FRINGE" decode --calib cal.yaml --out "$T/regular_file" good.png
row pattern-out-under-file    10 ""                "-" -- "$FRINGE" pattern --out "$T/regular_file/pat"
# A full disk: the file-size limit makes every write past 8 KB fail (EFBIG).
full() { (ulimit -f 16; "$FRINGE" decode --calib cal.yaml --outputs all --out "$(D full)" good.png); }
row out-disk-full             10 ""                "-" -- full
rows=$((rows + 1))
if [ -n "$(find "$(D full)" -name '.*tmp*' 2>/dev/null)" ]; then
	fail=$((fail + 1)); echo "  FAIL  out-disk-full: temporary files left: $(ls -A "$(D full)")"
else
	# Whatever was written before the disk filled up is complete: byte-identical to a normal run.
	"$FRINGE" decode --quiet --calib cal.yaml --outputs all --out "$(D fullref)" good.png
	bad=""
	for f in $(ls "$(D full)" 2>/dev/null); do cmp -s "$(D full)/$f" "$(D fullref)/$f" || bad="$bad $f"; done
	if [ -z "$bad" ]; then pass=$((pass + 1)); echo "  ok    out-disk-full-files-complete       ($(ls "$(D full)" 2>/dev/null | wc -l) complete files, no partial)"
	else fail=$((fail + 1)); echo "  FAIL  out-disk-full: partial files:$bad"; fi
fi
cfull() { (ulimit -f 16; "$FRINGE" calibrate --quiet --reference plane_0.yaml --targets plane_10.yaml=10 --out "$(D cfull)/cal.yaml"); }
row calib-out-disk-full       10 ""                "$(D cfull)" -- cfull

echo "bad_input: hostile files, names and destinations"
mkfifo fifo.png
cp good.png iend_trailer.png && printf 'bytes after IEND' >> iend_trailer.png
# Scene files each including the next 8 times (8^5 reads of the scene without a bound).
for i in 1 2 3 4; do
	printf '%%YAML:1.0\n---\ninclude: [b%d.yaml, b%d.yaml, b%d.yaml, b%d.yaml, b%d.yaml, b%d.yaml, b%d.yaml, b%d.yaml]\n' \
		$((i + 1)) $((i + 1)) $((i + 1)) $((i + 1)) $((i + 1)) $((i + 1)) $((i + 1)) $((i + 1)) > b$i.yaml
done
cp cuboid_beam.yaml b5.yaml
# timeout: a FIFO used to block forever, /dev/zero to read until memory ran out.
row frame-dev-zero            4 "character device" "$(D dz)" -- timeout 20 "$FRINGE" decode --calib cal.yaml \
	--out "$(D dz)" /dev/zero
row frame-fifo                4 "FIFO"             "$(D fifo)" -- timeout 20 "$FRINGE" decode --calib cal.yaml \
	--out "$(D fifo)" fifo.png
row profile-dev-zero          4 "character device" "$(D pz)" -- timeout 20 "$FRINGE" profile /dev/zero \
	--profile row:3 --out "$(D pz)"
row png-bytes-after-iend      0 ""                 "$(D iend)" -- dec iend iend_trailer.png
row png-offset-clips-strict   2 "png-strict"       "$(D strict)" -- dec strict --png-offset 5 --png-strict good.png
row profile-off-image         2 "row"              "$(D offimg)" -- dec offimg --outputs all --profile row:999 good.png
row scene-include-bomb        4 "files read"       "$(D bomb)" -- timeout 60 "$FRINGE" sim --scene b1.yaml \
	--pattern pat/pattern.png --out "$(D bomb)"
ln -s "$T/elsewhere" outlink
row out-is-a-symlink          10 "symbolic link"   "-" -- "$FRINGE" decode --calib cal.yaml --out outlink good.png
mkdir -p foreign && echo "a user's notes" > foreign/notes.txt
row out-foreign-folder        10 "not a fringe result" "-" -- "$FRINGE" decode --calib cal.yaml --out foreign good.png
# Checks beyond a row's exit code and message.
extra() { # NAME WHY(empty = ok)
	rows=$((rows + 1))
	if [ -z "$2" ]; then pass=$((pass + 1)); printf '  ok    %s\n' "$1"
	else fail=$((fail + 1)); printf '  FAIL  %-34s %s\n' "$1" "$2"; fi
}
extra out-foreign-folder-untouched "$([ "$(cat foreign/notes.txt)" = "a user's notes" ] && [ "$(ls foreign)" = notes.txt ] || echo "foreign/ was changed: $(ls foreign)")"
extra out-symlink-not-followed "$([ ! -e "$T/elsewhere" ] || echo "wrote through the symlink")"
# A clipped height.png is reported on stderr and in --json.
"$FRINGE" decode --calib cal.yaml --png-offset 5 --json --out "$(D clip)" good.png > clip.json 2> clip.err
extra png-offset-clips-reported "$(grep -q 'written as 0' clip.err && $PY -c 'import json,sys; sys.exit(0 if json.load(open("clip.json"))["frames"][0]["png_clipped"] > 0 else 1)' || echo "no count on stderr or in JSON: $(head -c 200 clip.err)")"
# Frames with one base name get distinct folders (reported); "...png" stays inside --out.
mkdir -p same/a same/b && cp good.png same/a/frame.png && cp sat/frame.png same/b/frame.png && cp good.png same/frame.tiff
cp good.png "same/...png"
"$FRINGE" decode --calib cal.yaml --keep-going --out "$(D same)" same/a/frame.png same/b/frame.png good.png \
	"same/...png" > same.out 2> same.err
extra same-name-frames-distinct "$([ -f "$(D same)/frame/summary.json" ] && [ -f "$(D same)/good/summary.json" ] && \
	[ -f "$(D same)/__/summary.json" ] && grep -q "shares the name 'frame'" same.err && \
	[ "$(ls "$(D same)" | LC_ALL=C sort | tr '\n' ' ')" = "__ frame good " ] || echo "folders: $(ls "$(D same)" | tr '\n' ' '); $(head -c 300 same.err)")"
# (same/b/frame.png is saturated: it fails, and frame_2 must not exist; frame/ is a's.)
extra same-name-frame-kept "$(grep -q '"frame":"same/a/frame.png"' "$(D same)/frame/summary.json" || echo "frame/ is not a's")"
"$FRINGE" decode --quiet --calib cal.yaml --out "$(D same2)" same/a/frame.png same/frame.tiff good.png 2> same2.err
extra same-stem-other-extension "$([ -d "$(D same2)/frame" ] && [ -d "$(D same2)/frame_2" ] || echo "folders: $(ls "$(D same2)" | tr '\n' ' ') $(head -c 200 same2.err)")"
extra nothing-outside-out "$([ ! -e "$T/out/summary.json" ] && [ ! -e "$T/out/height.png" ] || echo "files written into the parent of --out")"
# The temporary folder of a dead process is removed by the next run.
mkdir -p "$(D stale)" && mkdir "$(D stale)/.r.tmp-4194301-abcdef" && touch "$(D stale)/.r.tmp-4194301-abcdef/height.png"
touch "$(D stale)/.height.tmp4194302.tiff"
"$FRINGE" decode --quiet --calib cal.yaml --out "$(D stale)/r" good.png
extra stale-temps-removed "$([ -z "$(find "$(D stale)" -name '.*tmp*')" ] || echo "left: $(find "$(D stale)" -name '.*tmp*')")"
# A result folder is replaced as a whole: the second run's set only, with its manifest.
"$FRINGE" decode --quiet --calib cal.yaml --outputs all --out "$(D whole)" good.png
"$FRINGE" decode --quiet --calib cal.yaml --outputs tiff --out "$(D whole)" good.png
extra result-replaced-whole "$([ "$(ls "$(D whole)" | tr '\n' ' ')" = "height.tiff summary.json " ] || echo "holds: $(ls "$(D whole)" | tr '\n' ' ')")"
# SIGTERM during a run of many frames (sent once the first folder is published): exit 143, a
# message, finished folders complete, no temporary file. (A background job of a script ignores
# SIGINT, as the shell asks; the fault injector raises SIGINT in a foreground run.)
mkdir -p many && for i in $(seq 1 40); do cp good.png many/f$i.png; done
"$FRINGE" decode --calib cal.yaml --outputs all --out "$(D int)" many > /dev/null 2> int.err & pid=$!
for i in $(seq 1 600); do [ -e "$(D int)/f1/summary.json" ] && break; sleep 0.1; done
kill -TERM $pid; rc=0; wait $pid || rc=$?
extra sigterm-stops-cleanly "$([ $rc = 143 ] && grep -q 'stopped by SIGTERM' int.err && [ -z "$(find "$(D int)" -name '.*tmp*')" ] || echo "exit $rc, $(find "$(D int)" -name '.*tmp*' | head -2) $(tail -c 200 int.err)")"
n_int=$(ls "$(D int)" 2>/dev/null | wc -l)
bad_sets=0; for d in "$(D int)"/*/; do [ -d "$d" ] && { $PY "$ROOT/tests/faults/check_set.py" "$d" > /dev/null || bad_sets=$((bad_sets + 1)); }; done
extra sigterm-finished-sets-complete "$([ $bad_sets = 0 ] && [ "$n_int" -lt 40 ] || echo "$bad_sets incomplete of $n_int (40 = not interrupted)")"

echo "bad_input: $rows rows, $pass passed, $fail failed, $gaps known gaps"
[ "$fail" = 0 ]
