"""PEP 517 build backend for `pip install ./python`, with no build requirements.

The module is built by the repository's Makefile (`make python`) for the
interpreter pip runs, so it needs only what `make deps` installs (a C++
compiler, OpenCV and the other host libraries, Debian's pybind11-dev, and the
interpreter's headers); nothing is downloaded for the build. The wheel holds
fringe/__init__.py and the extension, tagged for this interpreter and
platform.
"""
import base64
import hashlib
import os
import re
import subprocess
import sys
import sysconfig
import tempfile
import zipfile

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
NAME = "fringe"


def _version():
    with open(os.path.join(ROOT, "libfringe", "include", "fringe", "common.h"), encoding="utf-8") as f:
        text = f.read()
    parts = [re.search(r"#define FRINGE_VERSION_%s (\d+)" % p, text).group(1) for p in ("MAJOR", "MINOR", "PATCH")]
    return ".".join(parts)


def _tag():
    impl = sys.implementation.name
    short = {"cpython": "cp"}.get(impl, impl[:2])
    ver = "%d%d" % sys.version_info[:2]
    plat = re.sub(r"[-.]", "_", sysconfig.get_platform())
    return "%s%s-%s%s-%s" % (short, ver, short, ver, plat)


def _metadata():
    return ("Metadata-Version: 2.1\nName: %s\nVersion: %s\n"
            "Summary: libfringe: single-frame 3D scanning from De Bruijn colour-coded fringes\n"
            "License: see the repository's LICENSE\nRequires-Python: >=3.8\nRequires-Dist: numpy\n") % (
                NAME, _version())


def _dist_info():
    return "%s-%s.dist-info" % (NAME, _version())


def get_requires_for_build_wheel(config_settings=None):
    return []


def prepare_metadata_for_build_wheel(metadata_directory, config_settings=None):
    d = os.path.join(metadata_directory, _dist_info())
    os.makedirs(d, exist_ok=True)
    with open(os.path.join(d, "METADATA"), "w", encoding="utf-8") as f:
        f.write(_metadata())
    return _dist_info()


def _record_line(arcname, data):
    digest = base64.urlsafe_b64encode(hashlib.sha256(data).digest()).rstrip(b"=").decode()
    return "%s,sha256=%s,%d\n" % (arcname, digest, len(data))


def build_wheel(wheel_directory, config_settings=None, metadata_directory=None):
    # FRINGE_BUILDDIR / FRINGE_PY_DIR (for the repository's own test): build
    # there instead of the default build folder and a fresh module folder.
    with tempfile.TemporaryDirectory(prefix="fringe-wheel-") as fresh:
        tmp = os.environ.get("FRINGE_PY_DIR") or fresh
        jobs = str(os.cpu_count() or 1)
        cmd = ["make", "-C", ROOT, "-j" + jobs, "--no-print-directory", "python",
               "PYTHON=" + sys.executable, "PY_DIR=" + tmp]
        if os.environ.get("FRINGE_BUILDDIR"):
            cmd.append("BUILDDIR=" + os.environ["FRINGE_BUILDDIR"])
        print("fringe: " + " ".join(cmd), file=sys.stderr)
        subprocess.run(cmd, check=True, stdout=sys.stderr)
        ext = sysconfig.get_config_var("EXT_SUFFIX") or ".so"
        files = [(NAME + "/__init__.py", os.path.join(tmp, NAME, "__init__.py")),
                 (NAME + "/_fringe" + ext, os.path.join(tmp, NAME, "_fringe.so"))]
        tag = _tag()
        wheel = "%s-%s-%s.whl" % (NAME, _version(), tag)
        info = _dist_info()
        meta = {
            info + "/METADATA": _metadata().encode(),
            info + "/WHEEL": ("Wheel-Version: 1.0\nGenerator: fringe build_backend\nRoot-Is-Purelib: false\n"
                              "Tag: %s\n" % tag).encode(),
            info + "/top_level.txt": (NAME + "\n").encode(),
        }
        record = ""
        with zipfile.ZipFile(os.path.join(wheel_directory, wheel), "w", zipfile.ZIP_DEFLATED) as z:
            for arc, path in files:
                with open(path, "rb") as f:
                    data = f.read()
                z.writestr(zipfile.ZipInfo(arc, date_time=(2020, 1, 1, 0, 0, 0)), data,
                           compress_type=zipfile.ZIP_DEFLATED)
                record += _record_line(arc, data)
            for arc, data in meta.items():
                z.writestr(arc, data)
                record += _record_line(arc, data)
            record += info + "/RECORD,,\n"
            z.writestr(info + "/RECORD", record)
    return wheel
