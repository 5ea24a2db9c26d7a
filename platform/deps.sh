#!/usr/bin/env bash
# Installs the Debian packages named in platform/packages/<list>.txt for each
# list given (sim, rpi, test, cross-aarch64-linux-gnu, ...), as root and
# non-interactively. Does nothing when every package is already installed.
# A line may name a foreign-architecture package (check:arm64); that
# architecture is added to dpkg first.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)

want=()
for list in "$@"; do
	f="$here/packages/$list.txt"
	[ -f "$f" ] || { echo "deps: no package list $f" >&2; exit 2; }
	while read -r pkg _; do
		[ -n "$pkg" ] && [ "${pkg#\#}" = "$pkg" ] && want+=("$pkg")
	done < "$f"
done

# Installed? A bare name means the native architecture's package (with
# check:arm64 beside it, `dpkg-query check` lists both); Architecture: all
# packages have no arch-qualified name, so fall back to the bare one.
native=$(dpkg --print-architecture)
installed() {
	local st
	case "$1" in
	*:*) st=$(dpkg-query -W -f='${db:Status-Status}' "$1" 2>/dev/null) ;;
	*) st=$(dpkg-query -W -f='${db:Status-Status}' "$1:$native" 2>/dev/null) ||
		st=$(dpkg-query -W -f='${db:Status-Status}' "$1" 2>/dev/null) ;;
	esac
	[ "$st" = installed ]
}
missing=()
for pkg in "${want[@]}"; do
	installed "$pkg" || missing+=("$pkg")
done
[ ${#missing[@]} -eq 0 ] && exit 0

if [ "$(id -u)" != 0 ]; then
	echo "deps: these packages are missing; install them as root (make deps): ${missing[*]}" >&2
	exit 1
fi
echo "deps: installing ${missing[*]}"
for pkg in "${missing[@]}"; do
	case "$pkg" in
	*:*) arch=${pkg#*:}
	     dpkg --print-foreign-architectures | grep -qx "$arch" || dpkg --add-architecture "$arch" ;;
	esac
done
export DEBIAN_FRONTEND=noninteractive
apt-get update -qq
apt-get install -y -qq --no-install-recommends "${missing[@]}" > /tmp/fringe-deps.log 2>&1 || {
	tail -20 /tmp/fringe-deps.log >&2; echo "deps: apt-get install failed (log: /tmp/fringe-deps.log)" >&2; exit 1; }
echo "deps: done"
