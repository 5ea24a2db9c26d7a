#!/usr/bin/env bash
# (SAN_FLAGS: the sanitizer flags the library was built with, if any.)
# make install into a DESTDIR: the installed library is found through
# pkg-config and links statically and dynamically into a separate C program;
# make uninstall removes everything again; nothing is written outside DESTDIR.
set -euo pipefail
cd "$(dirname "$0")/../.."
d=$(mktemp -d)
trap 'rc=$?; [ $rc = 0 ] || { echo "install: failed (exit $rc)"; tail -20 "$d"/*.log 2>/dev/null; }; rm -rf "$d"' EXIT
dest=$d/root
make --no-print-directory -s BUILDDIR="$BUILD" SANITIZE="${SANITIZE:-}" install DESTDIR="$dest" PREFIX=/usr/local > "$d/install.log" 2>&1
for f in usr/local/lib/libfringe.a usr/local/lib/libfringe.so usr/local/include/fringe/fringe.h \
	usr/local/lib/pkgconfig/libfringe.pc usr/local/bin/fringe; do
	[ -e "$dest/$f" ] || { echo "install: $f missing"; exit 1; }
done
cat > "$d/two_lines.c" <<'C'
#include <fringe/fringe.h>
#include <stdio.h>
int main(void) { printf("%u %s\n", (unsigned)fringe_version(), fringe_strerror(FRINGE_ERR_RANGE)); return fringe_version() == FRINGE_VERSION ? 0 : 1; }
C
export PKG_CONFIG_PATH=$dest/usr/local/lib/pkgconfig PKG_CONFIG_SYSROOT_DIR=$dest
flags=$(pkg-config --cflags --libs libfringe)
libdir=$(pkg-config --variable=libdir libfringe) # already under the sysroot
# dynamic: against libfringe.so, run with the installed library
cc -std=c99 -Wall -Werror ${SAN_FLAGS:-} -o "$d/dyn" "$d/two_lines.c" $flags
LD_LIBRARY_PATH=$libdir "$d/dyn" > "$d/dyn.out"
ldd "$d/dyn" | grep -q "libfringe.so.$(sed -n 's/^#define FRINGE_VERSION_MAJOR //p' libfringe/include/fringe/common.h)" ||
	{ echo "install: the dynamic program does not use libfringe.so.<major>"; exit 1; }
# static: the same program against libfringe.a
cc -std=c99 -Wall -Werror ${SAN_FLAGS:-} -o "$d/sta" "$d/two_lines.c" $(pkg-config --cflags libfringe) "$libdir/libfringe.a"
"$d/sta" > "$d/sta.out"
! ldd "$d/sta" | grep -q libfringe || { echo "install: the static program still needs libfringe.so"; exit 1; }
cmp -s "$d/dyn.out" "$d/sta.out" || { echo "install: static and dynamic programs disagree"; exit 1; }
make --no-print-directory -s BUILDDIR="$BUILD" SANITIZE="${SANITIZE:-}" uninstall DESTDIR="$dest" PREFIX=/usr/local > /dev/null 2>&1
left=$(find "$dest" -type f -o -type l)
[ -z "$left" ] || { echo "uninstall left: $left"; exit 1; }
echo "install: pkg-config finds libfringe; a C program links dynamically and statically ($(cat "$d/dyn.out")); uninstall is clean"
