"""The Python module against the fringe command: the same frame and
calibration give the same heights, points, mask, quality and colour, bit for
bit; the pattern equals `fringe pattern`'s; the grey-mode phase is right on a
synthetic image; errors carry the command's exit codes.

Run by `make test` (test-python) with FRINGE set to the fringe binary and the
module built by `make python` on PYTHONPATH.
"""
import os
import re
import subprocess

import numpy as np
import pytest
from PIL import Image

import fringe

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SCENES = os.path.join(ROOT, "platform", "sim", "scenes")
FRINGE = os.environ.get("FRINGE", os.path.join(ROOT, "build", os.uname().machine, "bin", "fringe"))


def run(*args):
    subprocess.run([FRINGE, *args, "--quiet"], check=True, cwd=ROOT)


def read_ply(path):
    """Vertices of a binary little-endian PLY as a numpy structured array, and its header lines."""
    with open(path, "rb") as f:
        data = f.read()
    end = data.index(b"end_header\n") + len(b"end_header\n")
    header = data[:end].decode().splitlines()
    assert "format binary_little_endian 1.0" in header
    types = {"float": "<f4", "double": "<f8", "uchar": "u1", "uint8": "u1", "int": "<i4", "uint": "<u4",
             "float32": "<f4", "uint16": "<u2", "ushort": "<u2"}
    fields, count, in_vertex = [], 0, False
    for line in header:
        w = line.split()
        if w[0] == "element":
            in_vertex = w[1] == "vertex"
            if in_vertex:
                count = int(w[2])
        elif w[0] == "property" and in_vertex:
            fields.append((w[-1], types[w[1]]))
    return np.frombuffer(data, dtype=np.dtype(fields), count=count, offset=end), header


@pytest.fixture(scope="session")
def scan(tmp_path_factory):
    """A half-size calibration, one fan-blade frame, and the command's outputs for it."""
    d = tmp_path_factory.mktemp("fringe")
    run("pattern", "--out", str(d / "pattern"))
    run("calibrate", "--reference", os.path.join(SCENES, "plane_0.yaml"),
        "--targets", "%s=10,%s=20" % (os.path.join(SCENES, "plane_10.yaml"), os.path.join(SCENES, "plane_20.yaml")),
        "--pattern", str(d / "pattern" / "pattern.yaml"), "--camera-scale", "0.5", "--out", str(d / "calib.yaml"))
    run("sim", "--scene", os.path.join(SCENES, "half", "fan_blade.yaml"),
        "--pattern", str(d / "pattern" / "pattern.png"), "--seed", "1", "--out", str(d / "frame"))
    run("decode", "--calib", str(d / "calib.yaml"), "--out", str(d / "out"), "--outputs", "ply,tiff,mask,quality",
        "--organised", str(d / "frame" / "frame.png"))
    return d


@pytest.fixture(scope="session")
def decoded(scan):
    cal = fringe.Calibration.load(str(scan / "calib.yaml"))
    frame = np.asarray(Image.open(scan / "frame" / "frame.png").convert("RGB"))
    return cal, frame, cal.decode(frame)


def same_bits(a, b):
    a, b = np.ascontiguousarray(a), np.ascontiguousarray(b)
    return a.shape == b.shape and a.dtype.itemsize == b.dtype.itemsize and \
        np.array_equal(a.view(np.uint8), b.view(np.uint8))


def test_compact_calibration_gives_the_same_heights(scan, decoded):
    """The compact file converted from the YAML one: the same heights and points, bit for bit."""
    cal, frame, r = decoded
    run("calibrate", "--convert", str(scan / "calib.yaml"), "--out", str(scan / "calib.fcal"))
    assert os.path.getsize(scan / "calib.fcal") * 3 < os.path.getsize(scan / "calib.yaml")
    compact = fringe.Calibration.load(str(scan / "calib.fcal"))
    assert (compact.width, compact.height, compact.model) == (cal.width, cal.height, cal.model)
    rc = compact.decode(frame)
    assert same_bits(rc.height, r.height) and same_bits(rc.points, r.points) and rc.valid == r.valid


def test_version_is_the_commands():
    out = subprocess.run([FRINGE, "--version"], check=True, capture_output=True, text=True).stdout
    assert re.match(r"\d+\.\d+\.\d+$", fringe.__version__)
    assert fringe.__version__ in out


def test_decode_equals_the_command(scan, decoded):
    cal, frame, r = decoded
    h, w = frame.shape[:2]
    assert (cal.width, cal.height) == (w, h)
    assert r.height.shape == (h, w) and r.height.dtype == np.float32
    assert r.points.shape == (h, w, 3) and r.points.dtype == np.float32
    assert r.mask.dtype == bool and r.quality.dtype == np.uint8 and r.colour.shape == (h, w, 3)
    assert 0.5 * h * w < r.valid == int(r.mask.sum())

    tiff = np.asarray(Image.open(scan / "out" / "height.tiff"), dtype=np.float32)
    assert same_bits(r.height, tiff), "height differs from the command's height.tiff"
    assert np.array_equal(np.isnan(r.height), ~r.mask)
    mask = np.asarray(Image.open(scan / "out" / "mask.png"))
    assert np.array_equal(mask > 0, r.mask)

    v, header = read_ply(scan / "out" / "cloud.ply")
    valid = r.mask.ravel()
    if len(v) == h * w:   # organised: every pixel
        pts = np.stack([v["x"], v["y"], v["z"]], axis=-1).reshape(h, w, 3)
        assert same_bits(pts[r.mask], r.points[r.mask])
        sel = valid
    else:                 # organised without invalid vertices: the valid pixels in row-major order
        pts = np.stack([v["x"], v["y"], v["z"]], axis=-1)
        assert same_bits(pts, r.points.reshape(-1, 3)[valid])
        sel = slice(None)
    rgb = np.stack([v["red"], v["green"], v["blue"]], axis=-1)
    assert np.array_equal(rgb[sel] if len(v) == h * w else rgb, r.colour.reshape(-1, 3)[valid])
    # the cloud's quality is the decoder's confidence / 255 (docs/FORMATS.md), not r.quality (modulation)
    q = (v["quality"][sel] if len(v) == h * w else v["quality"]).astype(np.float64)
    assert len(q) == int(valid.sum()) and ((q > 0) & (q <= 1)).all()
    assert np.array_equal(np.float32(np.round(q * 255)) / np.float32(255), q.astype(np.float32))
    finite = np.isfinite(r.points).all(axis=-1)
    assert np.array_equal(finite, r.mask) or not cal.has_camera


def test_bgr_frames_decode_alike(decoded):
    cal, frame, r = decoded
    b = cal.decode(np.ascontiguousarray(frame[..., ::-1]), bgr=True)
    assert same_bits(b.height, r.height) and same_bits(b.points, r.points)
    assert np.array_equal(b.colour, r.colour) and np.array_equal(b.mask, r.mask)


def test_planes_are_views_not_copies(decoded):
    _, _, r = decoded
    for name in ("height", "points", "mask", "phase", "phase_q16", "quality", "colour", "flags"):
        a, b = getattr(r, name), getattr(r, name)
        assert not a.flags.owndata and np.shares_memory(a, b), name
    h = r.height
    del r  # the view keeps its result alive
    assert np.isfinite(h).any()


def test_phase_matches_the_fixed_point_plane(decoded):
    _, _, r = decoded
    q = r.phase_q16
    ok = q != 0xFFFFFFFF
    assert (ok >= r.mask).all() and (r.flags[ok] & fringe.FLAG_VALID).all()
    assert np.array_equal(r.phase[ok], q[ok] / 65536.0)
    assert np.isnan(r.phase[~ok]).all()


def test_errors_carry_the_commands_exit_codes(scan, decoded):
    cal, frame, _ = decoded
    with pytest.raises(fringe.Error) as e:
        fringe.Calibration.load(str(scan / "missing.yaml"))
    assert e.value.exit_code == 3
    with pytest.raises(fringe.Error) as e:
        cal.decode(frame.astype(np.float32))
    assert e.value.exit_code == 4 and "uint8" in str(e.value)
    with pytest.raises(fringe.Error) as e:
        cal.decode(frame[:100])
    assert e.value.exit_code == 4
    with pytest.raises(fringe.Error) as e:
        cal.decode(np.zeros_like(frame))
    assert e.value.exit_code == 5


def test_pattern_equals_the_commands(scan):
    p = fringe.Pattern()
    img = p.image()
    assert img.shape == (768, 1024, 3) and img.dtype == np.uint8
    assert np.array_equal(img, np.asarray(Image.open(scan / "pattern" / "pattern.png").convert("RGB")))
    assert (p.k, p.n, p.period, p.count) == (3, 4, 16.0, 64)
    assert len(p.sequence) == 64 and p.sequence.max() < 3
    loaded = fringe.Pattern.load(str(scan / "pattern" / "pattern.yaml"))
    assert np.array_equal(loaded.sequence, p.sequence)
    with pytest.raises(fringe.Error) as e:
        fringe.Pattern(period=2)
    assert e.value.exit_code == 2


def test_grey_wrapped_phase():
    h, w, period = 64, 640, 20.0
    x = np.arange(w) + 0.5
    truth = (2 * np.pi * x / period) % (2 * np.pi)   # 0 at each trough
    row = 30 + 180 * (1 - np.cos(truth)) / 2
    img = np.tile(np.round(row).astype(np.uint8), (h, 1))
    g = fringe.wrapped_phase(img, period=period)
    assert g.phase.shape == (h, w) and g.phase.dtype == np.float32
    assert g.mask.mean() > 0.8
    err = np.angle(np.exp(1j * (g.phase[g.mask] - np.broadcast_to(truth, (h, w))[g.mask])))
    assert np.abs(err).max() < 0.1, np.abs(err).max()
    measured = fringe.wrapped_phase(img)
    assert abs(measured.period - period) < 0.2
