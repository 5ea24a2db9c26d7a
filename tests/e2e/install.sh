#!/usr/bin/env bash
# (SAN_FLAGS: the sanitizer flags the library was built with, if any.)
# make install into a DESTDIR: the installed library is found through
# pkg-config and through CMake's find_package (an outside CMake project),
# and links statically and dynamically; the installed fringe runs a shipped
# scene outside the repository; the man page renders and the bash completion
# completes; make uninstall removes everything again; nothing is written
# outside DESTDIR.
set -euo pipefail
cd "$(dirname "$0")/../.."
d=$(mktemp -d)
trap 'rc=$?; [ $rc = 0 ] || { echo "install: failed (exit $rc)"; tail -20 "$d"/*.log 2>/dev/null; }; rm -rf "$d"' EXIT
dest=$d/root
VERSION=$(sed -n 's/^#define FRINGE_VERSION_\(MAJOR\|MINOR\|PATCH\) //p' libfringe/include/fringe/common.h | paste -sd.)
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
# An outside CMake project: find_package(libfringe) and its imported targets.
for f in usr/local/lib/cmake/libfringe/libfringe-config.cmake usr/local/lib/cmake/libfringe/libfringe-config-version.cmake \
	usr/local/share/man/man1/fringe.1 usr/local/share/bash-completion/completions/fringe \
	usr/local/share/fringe/scenes/plane_0.yaml usr/local/share/fringe/scenes/rig.yaml; do
	[ -e "$dest/$f" ] || { echo "install: $f missing"; exit 1; }
done
mkdir -p "$d/cm"
cp "$d/two_lines.c" "$d/cm/two_lines.c"
cat > "$d/cm/CMakeLists.txt" <<'CM'
cmake_minimum_required(VERSION 3.13)
project(outside C)
find_package(libfringe 0.1 REQUIRED)
add_executable(dyn two_lines.c)
target_link_libraries(dyn PRIVATE libfringe::fringe)
add_executable(sta two_lines.c)
target_link_libraries(sta PRIVATE libfringe::fringe_static)
CM
cmake -S "$d/cm" -B "$d/cm/b" -DCMAKE_PREFIX_PATH="$dest/usr/local" -DCMAKE_C_FLAGS="${SAN_FLAGS:-}" \
	-DCMAKE_EXE_LINKER_FLAGS="${SAN_FLAGS:-}" > "$d/cmake.log" 2>&1
cmake --build "$d/cm/b" > "$d/cmake-build.log" 2>&1
"$d/cm/b/dyn" > "$d/cm.out" && "$d/cm/b/sta" >> "$d/cm.out"
ldd "$d/cm/b/dyn" | grep -q "$dest/usr/local/lib/libfringe.so" ||
	{ echo "install: the CMake program does not use the installed libfringe.so"; exit 1; }
! ldd "$d/cm/b/sta" | grep -q libfringe || { echo "install: libfringe::fringe_static is not static"; exit 1; }
sed -i 's/find_package(libfringe 0.1 REQUIRED)/find_package(libfringe 9 REQUIRED)/' "$d/cm/CMakeLists.txt"
if cmake -S "$d/cm" -B "$d/cm/b9" -DCMAKE_PREFIX_PATH="$dest/usr/local" > /dev/null 2>&1; then
	echo "install: find_package(libfringe 9) accepted version $VERSION"; exit 1
fi
# The installed fringe outside the repository finds the installed scenes.
bin=$dest/usr/local/bin/fringe
(cd "$d" && "$bin" pattern -q -o "$d/pat" && "$bin" sim -q --scene platform/sim/scenes/half/plane_0.yaml \
	--pattern "$d/pat/pattern.png" -o "$d/sim") > "$d/outside.log" 2>&1 ||
	{ echo "install: the installed fringe cannot run a shipped scene outside the repository"; cat "$d/outside.log"; exit 1; }
# The man page renders without warnings and holds every command's help.
warn=$(groff -man -Tutf8 -ww -z "$dest/usr/local/share/man/man1/fringe.1" 2>&1)
[ -z "$warn" ] || { echo "install: fringe.1: $warn"; exit 1; }
page=$(MANWIDTH=100 man -l "$dest/usr/local/share/man/man1/fringe.1" 2>/dev/null)
for c in $("$bin" --help | awk '/^commands:/{on=1; next} on && /^$/{exit} on {print $1}'); do
	grep -q "fringe $c" <<< "$page" || { echo "install: the man page lacks fringe $c"; exit 1; }
done
# Bash completion: commands, and each command's options.
comp() { bash -c 'source "$1"; shift; COMP_WORDS=("$@"); COMP_CWORD=$(($# - 1)); _fringe; echo "${COMPREPLY[*]}"' _ \
	"$dest/usr/local/share/bash-completion/completions/fringe" "$@"; }
[ "$(comp fringe sca)" = scan ] || { echo "install: completion of 'fringe sca' is '$(comp fringe sca)'"; exit 1; }
[ "$(comp fringe decode --cal)" = --calib ] || { echo "install: completion of 'fringe decode --cal' is '$(comp fringe decode --cal)'"; exit 1; }
[ "$(comp fringe help cal | tr '\n' ' ')" = "calibrate calibrate-camera " ] ||
	{ echo "install: completion of 'fringe help cal' is '$(comp fringe help cal)'"; exit 1; }
make --no-print-directory -s BUILDDIR="$BUILD" SANITIZE="${SANITIZE:-}" uninstall DESTDIR="$dest" PREFIX=/usr/local > /dev/null 2>&1
left=$(find "$dest" -type f -o -type l)
[ -z "$left" ] || { echo "uninstall left: $left"; exit 1; }
echo "install: pkg-config and find_package(libfringe) find libfringe; C programs link dynamically and statically ($(cat "$d/dyn.out")); the installed fringe runs shipped scenes outside the repository; man page and bash completion work; uninstall is clean"
