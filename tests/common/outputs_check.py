#!/usr/bin/python3
"""Independent checks of one scan's output folder for tests/e2e/outputs.sh
(Debian's python3 with numpy and Pillow; the PLY is read through
ply_dump.py, i.e. meshio). No OpenCV: PNG chunks (signature, every CRC,
IHDR, IEND, tEXt) by our own parser and the pixels by Pillow; baseline TIFF
(one 32-bit IEEE float sample, uncompressed strips, either byte order) by our
own reader.

    outputs_check.py DIR [--ascii DIR2] [--organised DIR3] [--points N] [--profile-row Y]

DIR: the scan's folder (cloud.ply binary, height.png, height.tiff, mask.png,
preview.png, profile_*.csv/png, report.png). DIR2: cloud.ply in ASCII of the
same frame; DIR3: organised cloud.ply of the same frame. --points: the number
of points the scan reported. Prints one line per check; exits 1 on a failure."""
import struct
import subprocess
import sys
import zlib
from pathlib import Path

import meshio
import numpy as np
from PIL import Image

HERE = Path(__file__).resolve().parent
failures = 0


def ok(cond, what):
    global failures
    print("outputs: %s %s" % ("  ok  " if cond else "  FAIL", what))
    if not cond:
        failures += 1
    return cond


def read_png(path):
    d = Path(path).read_bytes()
    if d[:8] != b"\x89PNG\r\n\x1a\n":
        raise ValueError("%s: not a PNG signature" % path)
    pos, idat, text, ihdr, seen_end = 8, [], {}, None, False
    while pos < len(d):
        n, = struct.unpack(">I", d[pos:pos + 4])
        typ = d[pos + 4:pos + 8]
        body = d[pos + 8:pos + 8 + n]
        crc, = struct.unpack(">I", d[pos + 8 + n:pos + 12 + n])
        if len(body) != n or zlib.crc32(typ + body) & 0xFFFFFFFF != crc:
            raise ValueError("%s: chunk %r truncated or bad CRC" % (path, typ))
        if typ == b"IHDR":
            ihdr = struct.unpack(">IIBBBBB", body)
        elif typ == b"IDAT":
            idat.append(body)
        elif typ == b"tEXt":
            k, v = body.split(b"\0", 1)
            text[k.decode("latin-1")] = v.decode("latin-1")
        elif typ == b"IEND":
            seen_end = True
            break
        pos += 12 + n
    if ihdr is None or not idat or not seen_end:
        raise ValueError("%s: missing IHDR, IDAT or IEND" % path)
    w, h, depth, ctype, _, _, interlace = ihdr
    # The chunks are sound; the pixels come from Pillow (another independent
    # decoder), checked against the header.
    with Image.open(path) as im:
        im.load()
        a = np.array(im)
    chans = {0: 1, 2: 3, 4: 2, 6: 4}[ctype]
    if a.ndim == 2:
        a = a[:, :, None]
    if a.shape != (h, w, chans):
        raise ValueError("%s: Pillow decoded %s, IHDR says %dx%dx%d" % (path, a.shape, h, w, chans))
    if depth == 16:
        a = a.astype(np.uint16)
    return a, depth, text


def read_tiff_f32(path):
    d = Path(path).read_bytes()
    bo = {b"II": "<", b"MM": ">"}.get(d[:2])
    if bo is None or struct.unpack(bo + "H", d[2:4])[0] != 42:
        raise ValueError("%s: not a TIFF" % path)
    off, = struct.unpack(bo + "I", d[4:8])
    n, = struct.unpack(bo + "H", d[off:off + 2])
    tags = {}
    size = {3: 2, 4: 4}
    text = {}
    for i in range(n):
        t, ty, cnt, val = struct.unpack(bo + "HHI4s", d[off + 2 + 12 * i:off + 14 + 12 * i])
        if ty == 2:  # ASCII, NUL-terminated
            p = off + 2 + 12 * i + 8 if cnt <= 4 else struct.unpack(bo + "I", val)[0]
            text[t] = d[p:p + cnt].rstrip(b"\0").decode("ascii")
            continue
        if ty not in size:
            continue
        fmt = bo + ("H" if ty == 3 else "I")
        if cnt * size[ty] <= 4:
            vals = list(struct.unpack(bo + ("H" if ty == 3 else "I") * cnt, val[:cnt * size[ty]]))
        else:
            p, = struct.unpack(bo + "I", val)
            vals = [struct.unpack(fmt, d[p + k * size[ty]:p + (k + 1) * size[ty]])[0] for k in range(cnt)]
        tags[t] = vals
    w, h = tags[256][0], tags[257][0]
    if tags.get(258, [1])[0] != 32 or tags.get(339, [1])[0] != 3 or tags.get(277, [1])[0] != 1:
        raise ValueError("%s: not one 32-bit float sample per pixel" % path)
    comp = tags.get(259, [1])[0]
    if comp not in (1, 8) or tags.get(317, [1])[0] != 1:
        raise ValueError("%s: compression %d (this reader takes none or Deflate, no predictor)" % (path, comp))
    strips = [d[o:o + c] for o, c in zip(tags[273], tags[279])]
    data = b"".join(zlib.decompress(x) for x in strips) if comp == 8 else b"".join(strips)
    read_tiff_f32.text = text  # ImageDescription (270), Software (305)
    read_tiff_f32.compression = comp
    if len(data) != 4 * w * h:
        raise ValueError("%s: %d bytes of samples, expected %d" % (path, len(data), 4 * w * h))
    return np.frombuffer(data, bo + "f4").reshape(h, w).astype(np.float32)


def read_ply(path):
    """With meshio (Debian's python3-meshio), as ply_dump.py reads it:
    (properties, float64 array of rows, header comments)."""
    m = meshio.read(str(path), file_format="ply")
    props = ["x", "y", "z"]
    cols = [np.asarray(m.points, dtype=np.float32)[:, i].astype(np.float64) for i in range(3)]
    for key in ("red", "green", "blue", "quality"):
        if key in m.point_data:
            a = np.asarray(m.point_data[key])
            if a.dtype == np.int8:  # meshio 7's binary uchar quirk, see ply_dump.py
                a = a.view(np.uint8)
            props.append(key)
            cols.append(a.astype(np.float64))
    comments = [ln for ln in Path(path).read_bytes().split(b"end_header")[0].decode("ascii").split("\n")
                if ln.startswith("comment")]
    return props, np.stack(cols, axis=1), comments


def read_range_grid(path):
    """A binary PLY with a range_grid element: (vertex structured array, grid
    as the vertex index per pixel or -1, header lines)."""
    data = Path(path).read_bytes()
    end = data.index(b"end_header\n") + len(b"end_header\n")
    header = data[:end].decode("ascii").split("\n")
    types = {"float": "<f4", "uchar": "u1"}
    fields, counts, el = [], {}, None
    for ln in header:
        w = ln.split()
        if w[:1] == ["element"]:
            el = w[1]
            counts[el] = int(w[2])
        elif w[:1] == ["property"] and el == "vertex":
            fields.append((w[2], types[w[1]]))
    v = np.frombuffer(data, np.dtype(fields), counts.get("vertex", 0), end)
    if "range_grid" not in counts:
        return v, None, header
    at = end + v.nbytes
    grid = np.full(counts["range_grid"], -1, np.int64)
    for i in range(counts["range_grid"]):
        n = data[at]
        at += 1
        if n:
            grid[i] = int.from_bytes(data[at:at + 4], "little")
            at += 4 * n
    if at != len(data):
        raise ValueError("%s: %d bytes after the range grid" % (path, len(data) - at))
    return v, grid, header


def ply_dump(path):
    """The independent reader as a program: tests/common/ply_dump.py's output."""
    r = subprocess.run(["/usr/bin/python3", str(HERE / "ply_dump.py"), str(path)], capture_output=True, text=True)
    if r.returncode != 0:
        raise ValueError("%s: ply_dump.py failed: %s" % (path, r.stderr.strip()[-300:]))
    head = r.stdout.split("\n", 2)
    n = int(head[0].split()[1])
    props = head[1].split()[1:]
    body = head[2].split()
    if len(body) != n * len(props):
        raise ValueError("%s: ply_dump.py printed %d values for %d vertices" % (path, len(body), n))
    return props, np.array(body, dtype=np.float64).reshape(n, len(props))


def main():
    args = sys.argv[1:]
    d = Path(args[0])
    opt = {args[i]: args[i + 1] for i in range(1, len(args) - 1, 2)}
    h = read_tiff_f32(d / "height.tiff")
    H, W = h.shape
    fin = np.isfinite(h)
    nvalid = int(fin.sum())
    ok(nvalid > 1000, "height.tiff: %dx%d, %d finite heights (NaN elsewhere, no inf: %s)"
       % (W, H, nvalid, not np.isinf(h).any()))
    ok(not np.isinf(h).any(), "height.tiff has no infinities")
    desc, soft = read_tiff_f32.text.get(270, ""), read_tiff_f32.text.get(305, "")
    ok(read_tiff_f32.compression == 8 and "units: mm" in desc and "invalid: NaN" in desc and soft.startswith("fringe "),
       "height.tiff: Deflate, %d bytes, ImageDescription %r, Software %r" % ((d / "height.tiff").stat().st_size, desc, soft))

    # PLY (binary) vs height.tiff, point for point.
    dp, dr = ply_dump(d / "cloud.ply")
    props, rows, comments = read_ply(d / "cloud.ply")
    ok(dp == props and np.array_equal(dr.astype(np.float32), rows.astype(np.float32)), "ply_dump.py opens cloud.ply: %d vertices, %s" % (len(dr), " ".join(dp)))
    head = (d / "cloud.ply").read_bytes()[:200]
    ok(b"format binary_little_endian 1.0" in head, "cloud.ply is binary little-endian")
    ok(props[:3] == ["x", "y", "z"] and props[3:6] == ["red", "green", "blue"],
       "cloud.ply properties %s" % " ".join(props))
    ok(len(rows) == nvalid, "cloud.ply has %d vertices = %d valid heights in height.tiff" % (len(rows), nvalid))
    if "--points" in opt:
        ok(len(rows) == int(opt["--points"]), "cloud.ply vertices = the scan's reported points (%s)" % opt["--points"])
    if len(rows) == nvalid:
        z = rows[:, 2].astype(np.float32)
        dz = np.abs(z - h[fin])  # row-major order on both sides
        ok(float(dz.max()) <= 1e-4, "z of every vertex = height.tiff at its pixel, row-major (max |dz| %.2g mm)" % dz.max())
        ok(np.isfinite(rows[:, :3]).all(), "every vertex finite")
        col = rows[:, 3:6]
        ok(col.min() >= 0 and col.max() <= 255 and col.max() > 20, "colours in 0..255 (max %d)" % col.max())
        # x, y lie in the rig's field of view on and above the plane (mm).
        ok(rows[:, 0].min() > -150 and rows[:, 0].max() < 150 and rows[:, 1].min() > -50 and rows[:, 1].max() < 180,
           "x %.1f..%.1f mm, y %.1f..%.1f mm inside the field of view"
           % (rows[:, 0].min(), rows[:, 0].max(), rows[:, 1].min(), rows[:, 1].max()))

    if "--ascii" in opt:
        pa, ra, _ = read_ply(Path(opt["--ascii"]) / "cloud.ply")
        ok(b"format ascii 1.0" in (Path(opt["--ascii"]) / "cloud.ply").read_bytes()[:200], "ASCII cloud.ply says ascii")
        same = pa == props and ra.shape == rows.shape and np.array_equal(ra.astype(np.float32), rows.astype(np.float32))
        ok(same, "ASCII and binary cloud.ply agree: same properties, %d vertices, identical float32 values" % len(ra))

    if "--organised" in opt:
        # The Stanford range grid (meshio does not know the element; read it here).
        vo, grid, header = read_range_grid(Path(opt["--organised"]) / "cloud.ply")
        ok("obj_info num_cols %d" % W in header and "obj_info num_rows %d" % H in header,
           "organised cloud.ply: obj_info num_cols %d, num_rows %d" % (W, H))
        ok(grid is not None and len(grid) == W * H, "organised cloud.ply: a range_grid of W * H entries")
        ok(np.isfinite(vo["z"]).all(), "organised cloud.ply: no NaN vertex")
        if grid is not None and len(grid) == W * H:
            g = grid.reshape(H, W)
            ok(np.array_equal(g >= 0, fin), "organised: a grid entry exactly where height.tiff is finite")
            ok(np.array_equal(vo["z"][g[fin]], h[fin]), "organised: the grid's vertex of (x, y) has z = height.tiff(x, y)")
            ro = np.stack([vo[k].astype(np.float64) for k in vo.dtype.names], axis=1)
            ok(np.array_equal(ro, rows), "organised vertices = the plain cloud")

    # height.png: 16 bit with scale and offset in tEXt, within scale / 2 of the TIFF.
    p, depth, text = read_png(d / "height.png")
    ok(depth == 16 and p.shape == (H, W, 1), "height.png: %dx%d, %d-bit grey" % (p.shape[1], p.shape[0], depth))
    scale = float(text.get("fringe:scale_mm", "nan"))
    offset = float(text.get("fringe:offset_mm", "nan"))
    ok(np.isfinite(scale) and scale > 0 and np.isfinite(offset) and text.get("fringe:invalid") == "0",
       "height.png tEXt: scale %s mm, offset %s mm, invalid 0, formula %r"
       % (text.get("fringe:scale_mm"), text.get("fringe:offset_mm"), text.get("fringe:formula")))
    v = p[:, :, 0].astype(np.float64)
    ok(np.array_equal(v > 0, fin), "height.png: value 0 exactly where height.tiff is NaN")
    err = np.abs(offset + v[fin] * scale - h[fin])
    ok(float(err.max()) <= scale / 2 * (1 + 1e-6) + 1e-6,
       "height.png within its precision scale/2 = %.4g mm of height.tiff (max %.4g mm)" % (scale / 2, err.max()))
    span = float(h[fin].max() - h[fin].min())
    ok(scale <= max(span / 65534 * 5, 0.001) * 1.000001, "scale %.4g mm suits the range %.2f mm (<= 5 x span/65534)"
       % (scale, span))

    m, depth, _ = read_png(d / "mask.png")
    ok(depth == 8 and m.shape == (H, W, 1) and set(np.unique(m)) <= {0, 255}, "mask.png: 8-bit, only 0 and 255")
    ok(np.array_equal(m[:, :, 0] == 255, fin), "mask.png: 255 exactly where height.tiff is valid")

    for name in ["preview.png", "report.png"] + sorted(x.name for x in d.glob("profile_*.png")):
        img, depth, _ = read_png(d / name)
        ok(img.shape[0] >= 100 and img.shape[1] >= 100 and img.std() > 5,
           "%s: valid %dx%d %d-bit image, not blank (std %.1f)" % (name, img.shape[1], img.shape[0], depth, img.std()))
    rep, _, _ = read_png(d / "report.png")
    ok(rep.shape[0] * rep.shape[1] >= 4 * W * H, "report.png holds the stages (%dx%d >= 4 frames)" % (rep.shape[1], rep.shape[0]))
    pre, _, _ = read_png(d / "preview.png")
    ok(pre.shape[1] > W and pre.shape[0] >= H, "preview.png: the map plus a colour bar (%dx%d)" % (pre.shape[1], pre.shape[0]))

    csvs = sorted(d.glob("profile_*.csv"))
    ok(len(csvs) >= 1, "%d profile CSV files" % len(csvs))
    if "--profile-row" in opt:
        y = int(opt["--profile-row"])
        f = d / ("profile_row%d.csv" % y)
        lines = f.read_text().strip().split("\n")
        ok(lines[0] == "distance_px,x_mm,y_mm,height_mm", "%s header %s" % (f.name, lines[0]))
        a = np.array([[float(t) for t in ln.split(",")] for ln in lines[1:]])
        ok(len(a) == W, "%s: %d samples = image width" % (f.name, len(a)))
        if len(a) == W:
            hz = a[:, 3].astype(np.float32)
            same_nan = np.array_equal(np.isnan(hz), ~fin[y])
            dd = np.abs(hz[fin[y]] - h[y][fin[y]])
            ok(same_nan and (dd.max() if dd.size else 0) <= 1e-5,
               "%s: height_mm = height.tiff row %d (NaN where invalid; max |d| %.2g mm)" % (f.name, y, dd.max() if dd.size else 0))
    for f in csvs:
        lines = f.read_text().strip().split("\n")
        a = np.array([[float(t) for t in ln.split(",")] for ln in lines[1:]])
        ok(a.shape[1] == 4 and np.isfinite(a[:, 3]).sum() > 10 and np.all(np.diff(a[:, 0]) > 0),
           "%s: %d samples, %d with a height, distance increasing" % (f.name, len(a), np.isfinite(a[:, 3]).sum()))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
