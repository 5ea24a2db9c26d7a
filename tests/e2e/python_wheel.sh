#!/usr/bin/env bash
# `pip install ./python` as the README says for Debian's python3: into a venv
# that sees the system packages (numpy), through the in-tree build backend
# (python/build_backend.py, no download); then `import fringe` outside the
# repository loads the installed module. The module already built for this
# interpreter by `make python` is reused (FRINGE_PY_DIR), so this checks the
# wheel and the install, not the compiler.
set -euo pipefail
build=${BUILD:?set BUILD to the build folder}
if [ -n "${SANITIZE:-}" ]; then echo "python_wheel: skipped (sanitizer build)"; exit 0; fi
root=$(cd "$(dirname "$0")/../.." && pwd)
d=$(mktemp -d)
trap 'rc=$?; [ $rc = 0 ] || { echo "python_wheel: failed (exit $rc)"; tail -20 "$d/pip.log" 2>/dev/null; }; rm -rf "$d"' EXIT
/usr/bin/python3 -m venv --system-site-packages "$d/venv"
FRINGE_BUILDDIR=$build FRINGE_PY_DIR=$build/python "$d/venv/bin/pip" install --no-index "$root/python" > "$d/pip.log" 2>&1
cd "$d"
out=$("$d/venv/bin/python" -c 'import fringe, sys; print(fringe.__version__, fringe.__file__)')
want=$(sed -n 's/^#define FRINGE_VERSION_\(MAJOR\|MINOR\|PATCH\) //p' "$root/libfringe/include/fringe/common.h" | paste -sd.)
case $out in
"$want $d/venv/"*) ;;
*) echo "python_wheel: import fringe gave '$out', expected version $want from the venv"; exit 1 ;;
esac
"$d/venv/bin/python" -c 'import fringe; p = fringe.Pattern(width=256, height=64); assert p.image().shape == (64, 256, 3)'
"$d/venv/bin/pip" uninstall -y fringe > /dev/null
echo "python_wheel: pip install ./python into a venv gives fringe $want, importable outside the repository"
