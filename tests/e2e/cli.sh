#!/usr/bin/env bash
# The command line's habits: `fringe --version`, `fringe help CMD`, short
# options (-o -q -v -j), "did you mean" for commands and options, the JSON
# error object of a failure with --json, numbers without trailing zeros in
# messages, no OpenCV log line, and a mesh (--outputs mesh) that trimesh-free
# numpy reads back: faces only between valid pixels, unit normals, STL that
# agrees with the PLY.
#
#   FRINGE=build/x86_64/bin/fringe BUILD=build/x86_64 bash tests/e2e/cli.sh
set -uo pipefail
fringe=${FRINGE:?set FRINGE to the fringe binary}
build=${BUILD:?set BUILD to the build folder}
cd "$(dirname "$0")/../.."
py=/usr/bin/python3
S=platform/sim/scenes
d=$build/e2e/cli
rm -rf "$d"
mkdir -p "$d"
fail=0
ok() { printf 'cli: ok   %s\n' "$1"; }
bad() { printf 'cli: FAIL %s\n' "$1"; fail=1; }
check() { if eval "$2"; then ok "$1"; else bad "$1"; fi; }

v=$("$fringe" --version)
check "--version: '$v'" '[[ $v =~ ^fringe\ [0-9]+\.[0-9]+\.[0-9]+\ \(simd:\ [^\)]+\)$ ]]'
check "fringe help scan = fringe scan --help" 'cmp -s <("$fringe" help scan) <("$fringe" scan --help)'
"$fringe" help nosuch > /dev/null 2> "$d/err"; rc=$?
check "fringe help nosuch: exit 2" '[ $rc = 2 ]'

"$fringe" sacn > /dev/null 2> "$d/err"; rc=$?
check "fringe sacn: exit 2 and 'did you mean scan?' ($(cat "$d/err"))" '[ $rc = 2 ] && grep -q "did you mean scan?" "$d/err"'
"$fringe" decode --calbi x.yaml -o "$d/x" x.png > /dev/null 2> "$d/err"; rc=$?
check "decode --calbi: exit 2 and 'did you mean --calib?'" '[ $rc = 2 ] && grep -q "did you mean --calib?" "$d/err"'
"$fringe" decode --zzzz 1 -o "$d/x" x.png > /dev/null 2> "$d/err"; rc=$?
check "decode --zzzz: no suggestion" '[ $rc = 2 ] && ! grep -q "did you mean" "$d/err"'

# Short options.
check "pattern -q -o DIR: quiet, writes DIR/pattern.png" \
	'[ -z "$("$fringe" pattern -q -o "$d/pat" 2>&1)" ] && [ -s "$d/pat/pattern.png" ]'
"$fringe" pattern -v -o "$d/pat2" 2> "$d/verbose" > /dev/null
check "pattern -v accepted" '[ -s "$d/pat2/pattern.png" ]'
"$fringe" decode -j 0 --calib "$d/none.yaml" -o "$d/x" "$d/pat/pattern.png" 2> "$d/err" > /dev/null; rc=$?
check "decode -j 0: --threads 0 accepted, fails on the missing calibration (exit 3)" '[ $rc = 3 ]'
"$fringe" decode -j 999 --calib "$d/none.yaml" -o "$d/x" "$d/pat/pattern.png" 2> "$d/err" > /dev/null; rc=$?
check "decode -j 999: exit 2, range without trailing zeros ($(cat "$d/err"))" \
	'[ $rc = 2 ] && grep -q "out of range \[0, 256\]" "$d/err"'

# --json: a failure is an object on stdout.
"$fringe" decode --json --calib "$d/none.yaml" -o "$d/x" "$d/pat/pattern.png" > "$d/json" 2> /dev/null; rc=$?
check "decode --json on a missing calibration: {ok: false, error, exit: $rc} on stdout ($(cat "$d/json"))" \
	"$py -c 'import json,sys; j=json.load(open(sys.argv[1])); sys.exit(not (j[\"ok\"] is False and j[\"exit\"] == $rc == 3 and \"none.yaml\" in j[\"error\"]))' '$d/json'"
"$fringe" sacn --json > "$d/json" 2> /dev/null; rc=$?
check "unknown command with --json: the error object" \
	"$py -c 'import json,sys; j=json.load(open(sys.argv[1])); sys.exit(not (j[\"ok\"] is False and j[\"exit\"] == 2))' '$d/json'"

# OpenCV stays silent: its imread warns "[ WARN:0@...] ... findDecoder" on a missing file.
"$fringe" eval --height "$d/missing.tiff" --truth "$d" > /dev/null 2> "$d/err"; rc=$?
check "eval of a missing height file: exit 3, no OpenCV log line ($(cat "$d/err"))" \
	'[ $rc = 3 ] && ! grep -q "WARN\|findDecoder" "$d/err"'

# A mesh of the fan blade at half size (decode with a quick one-plane calibration).
"$fringe" sim -q --scene $S/half/fan_blade.yaml --pattern "$d/pat/pattern.png" --seed 1 -o "$d/frame"
"$fringe" calibrate --reference $S/plane_0.yaml --targets $S/plane_20.yaml=20 --camera-scale 0.5 \
	--pattern "$d/pat/pattern.yaml" -o "$d/new/folder/calib.yaml" 2> "$d/calibrate.log" > /dev/null
check "calibrate asks for the bare reference plane once ($(grep -c "place the bare reference plane" "$d/calibrate.log"))" \
	'[ "$(grep -c "place the bare reference plane" "$d/calibrate.log")" = 1 ]'
check "calibrate prints the target height as 20 mm, not 20.000000" \
	'grep -q "place the plane at 20 mm" "$d/calibrate.log" && ! grep -q "20\.000000" "$d/calibrate.log"'
check "calibrate -o into a folder that does not exist creates it" '[ -s "$d/new/folder/calib.yaml" ]'
"$fringe" decode -q --calib "$d/new/folder/calib.yaml" -o "$d/mesh" --outputs mesh,tiff,normals "$d/frame/frame.png"
check "decode --outputs mesh,normals writes mesh.ply, mesh.stl, cloud.ply" \
	'[ -s "$d/mesh/mesh.ply" ] && [ -s "$d/mesh/mesh.stl" ] && [ -s "$d/mesh/cloud.ply" ]'
$py - "$d/mesh" <<'PY' || fail=1
import sys, struct
from pathlib import Path
import numpy as np
from PIL import Image
d = Path(sys.argv[1])
def ply(path):
    data = path.read_bytes()
    end = data.index(b"end_header\n") + 11
    head = data[:end].decode().split("\n")
    t = {"float": "<f4", "uchar": "u1"}
    el, props, counts = None, {}, {}
    for ln in head:
        w = ln.split()
        if w[:1] == ["element"]:
            el = w[1]; counts[el] = int(w[2]); props[el] = []
        elif w[:1] == ["property"] and w[1] != "list":
            props[el].append((w[2], t[w[1]]))
    v = np.frombuffer(data, np.dtype(props["vertex"]), counts["vertex"], end)
    return v, counts, data[end + v.nbytes:], head
h = np.asarray(Image.open(d / "height.tiff"), dtype=np.float32)
v, counts, rest, head = ply(d / "mesh.ply")
nf = counts["face"]
f = np.frombuffer(rest, np.dtype([("n", "u1"), ("i", "<i4", 3)]), nf)
res = []
def ok(c, m):
    print("cli: %s %s" % ("ok  " if c else "FAIL", m)); res.append(c)
ok((f["n"] == 3).all() and len(rest) == 13 * nf, "mesh.ply: %d vertices, %d triangles" % (len(v), nf))
ok(f["i"].min() >= 0 and f["i"].max() < len(v), "face indices within the vertices")
ok(np.isfinite(np.stack([v["x"], v["y"], v["z"]])).all(), "no NaN vertex")
n = np.stack([v["nx"], v["ny"], v["nz"]], axis=1)
ok(np.allclose(np.linalg.norm(n, axis=1), 1, atol=1e-5) and (n[:, 2] > 0).mean() > 0.99,
   "vertex normals unit length and facing up (%.3f %% up)" % (100 * (n[:, 2] > 0).mean()))
p = np.stack([v["x"], v["y"], v["z"]], axis=1).astype(np.float64)
e = [np.linalg.norm(p[f["i"][:, a]] - p[f["i"][:, b]], axis=1) for a, b in ((0, 1), (1, 2), (2, 0))]
ok(max(x.max() for x in e) < 8 * np.median(e[0]) * 1.5 + 1e-6, "no triangle edge across a depth edge (longest %.2f mm)" % max(x.max() for x in e))
# Every vertex's z is a valid height of the frame.
ok(np.isin(v["z"], h[np.isfinite(h)]).all(), "every vertex is a valid pixel's point (z in height.tiff)")
s = (d / "mesh.stl").read_bytes()
ns = struct.unpack_from("<I", s, 80)[0]
ok(ns == nf and len(s) == 84 + 50 * nf, "mesh.stl: %d triangles, %d bytes" % (ns, len(s)))
tri = np.frombuffer(s, np.dtype([("n", "<f4", 3), ("v", "<f4", (3, 3)), ("a", "<u2")]), ns, 84)
ok(np.array_equal(tri["v"], p.astype(np.float32)[f["i"]]), "mesh.stl triangles = mesh.ply faces")
ok((tri["n"][:, 2] > 0).all(), "STL facet normals face up")
c, cc, _, chead = ply(d / "cloud.ply")
ok(all(k in c.dtype.names for k in ("nx", "ny", "nz")), "cloud.ply carries normals")
ok(np.isfinite(np.stack([c["x"], c["y"], c["z"]])).all(), "cloud.ply: no NaN vertex")
sys.exit(0 if all(res) else 1)
PY
[ $fail = 0 ] && echo "cli: all passed"
exit $fail
