#!/usr/bin/env bash
# Boots the emulated-head guest prepared by prepare.sh and runs the checks in
# it; prints each check's result and exits non-zero on any failure, on a
# missing summary (the guest died) and on the timeout.
#
# Usage: run.sh GUEST_DIR RUN_DIR HW_CHECKS DLPC350_EMU [FRINGE]
#   GUEST_DIR   prepare.sh's output (guest.env)
#   RUN_DIR     results folder (emptied; shared read-write with the guest)
# Environment: EMUHEAD_TIMEOUT (whole guest run, s; default 480),
#   EMUHEAD_GROUPS (default "camera gpio projector display session"),
#   EMUHEAD_GROUP_TIMEOUT (per group, s; default 150),
#   EMUHEAD_ACCEL (kvm|tcg; default: kvm only on real VMX/SVM KVM).
# The guest sees this machine's root read-only (less /tmp, /run and
# /var/tmp, its own tmpfs), RUN_DIR read-write at /run/emuhead and GUEST_DIR
# read-only at /run/emuhead-guest; the binaries and guest.sh are copied into
# RUN_DIR/bin, so the tree may live anywhere.
set -euo pipefail
[ $# -ge 4 ] || { echo "usage: $0 GUEST_DIR RUN_DIR HW_CHECKS DLPC350_EMU [FRINGE]" >&2; exit 2; }
abs() { echo "$(cd "$(dirname "$1")" && pwd)/$(basename "$1")"; }
here=$(cd "$(dirname "$0")" && pwd)
guest=$(abs "$1")
run=$(abs "$2")
checks=$(abs "$3")
emu=$(abs "$4")
fringe=${5:+$(abs "$5")}
timeout_s=${EMUHEAD_TIMEOUT:-480}

die() { echo "emulated-head: run: $*" >&2; exit 1; }
[ -f "$guest/guest.env" ] || die "no prepared guest in $guest (run prepare.sh first)"
# shellcheck disable=SC1091
. "$guest/guest.env"
for f in "$GUEST_KERNEL" "$GUEST_INITRD" "$checks" "$emu"; do
	[ -e "$f" ] || die "missing $f"
done

rm -rf "$run" && mkdir -p "$run/bin"
cp "$here/guest.sh" "$checks" "$emu" "$run/bin/"
[ -n "$fringe" ] && cp "$fringe" "$run/bin/"
G=/run/emuhead/bin
cat > "$run/run.env" << EOF
EMUHEAD_CHECKS=$G/$(basename "$checks")
EMUHEAD_EMU=$G/$(basename "$emu")
EMUHEAD_FRINGE=${fringe:+$G/$(basename "$fringe")}
EMUHEAD_GROUPS="${EMUHEAD_GROUPS:-camera gpio projector display session}"
EMUHEAD_GROUP_TIMEOUT=${EMUHEAD_GROUP_TIMEOUT:-150}
EOF

# KVM only when it is real VMX/SVM KVM: /dev/kvm from kvm_pvm (nested PVM)
# boots a stock kernel to an emulation failure.
accel=${EMUHEAD_ACCEL:-}
if [ -z "$accel" ]; then
	accel=tcg
	if [ -w /dev/kvm ] && { [ -d /sys/module/kvm_intel ] || [ -d /sys/module/kvm_amd ]; }; then
		accel=kvm
	fi
fi
case $accel in
kvm) accel_args=(-accel kvm -cpu host) ;;
tcg) accel_args=(-accel tcg,thread=multi -cpu max) ;;
*) die "EMUHEAD_ACCEL must be kvm or tcg" ;;
esac

echo "emulated-head: booting $GUEST_KVER ($GUEST_PKGVER) under $accel, timeout ${timeout_s} s; console: $run/console.log"
t0=$(date +%s.%N)
set +e
timeout -k 10 "$timeout_s" qemu-system-x86_64 "${accel_args[@]}" -smp 2 -m 2048 \
	-nographic -vga none -no-reboot -nic none -monitor none -serial stdio \
	-kernel "$GUEST_KERNEL" -initrd "$GUEST_INITRD" \
	-append "console=ttyS0 quiet loglevel=4 panic=-1 emuhead_script=$G/guest.sh emuhead_modules=$GUEST_MODULES" \
	-virtfs local,path=/,mount_tag=hostroot,security_model=none,readonly=on,multidevs=remap \
	-virtfs local,path="$run",mount_tag=results,security_model=none \
	-virtfs local,path="$guest",mount_tag=guest,security_model=none,readonly=on \
	< /dev/null > "$run/console.log" 2>&1
qrc=$?
set -e
dt=$(echo "$(date +%s.%N) $t0" | awk '{printf "%.1f", $1 - $2}')

summary=$run/summary
if [ $qrc = 124 ] || [ $qrc = 137 ]; then
	echo "emulated-head: the guest did not finish within ${timeout_s} s"
fi
if [ ! -s "$summary" ]; then
	echo "emulated-head: no results from the guest (qemu exit $qrc after ${dt} s); console tail:"
	tail -40 "$run/console.log" | sed 's/^/  | /'
	echo "emulated-head: 0 passed, 1 failed"
	exit 1
fi
echo "emulated-head: guest run ${dt} s (qemu exit $qrc); results:"
grep -E '^(PASS|FAIL) ' "$summary" | sed 's/^/  /'
[ -f "$run/times" ] && echo "  group times (s): $(awk '{printf "%s %s  ", $2, $3}' "$run/times")"
pass=$(grep -c '^PASS ' "$summary" || true)
fail=$(grep -c '^FAIL ' "$summary" || true)
if ! grep -q '^SUMMARY ' "$summary"; then
	echo "emulated-head: the guest stopped before writing its SUMMARY line (console: $run/console.log)"
	fail=$((fail + 1))
fi
if [ $qrc = 124 ] || [ $qrc = 137 ]; then
	fail=$((fail + 1))
fi
if [ "$fail" != 0 ]; then
	echo "emulated-head: console tail:"
	tail -25 "$run/console.log" | sed 's/^/  | /'
fi
echo "emulated-head: $pass passed, $fail failed"
[ "$fail" = 0 ] && [ "$pass" -gt 0 ]
