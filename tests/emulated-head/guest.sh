#!/bin/bash
# PID 1 of the emulated-head guest (after switch_root into the host's root,
# read-only). Loads the modules, starts udev, builds the emulated head
# (vimc camera, gpio-sim trigger lines, a DLPC350 HID gadget on dummy_hcd
# answered by dlpc350_emu, the vkms display), runs the checks and writes
# /run/emuhead/summary (the results share, the host's run folder), then
# powers off. PID 1 must never exit (the kernel would panic), so every path
# ends in poweroff.
#
# Reads /run/emuhead/run.env (written by run.sh):
#   EMUHEAD_CHECKS  hw_checks binary       EMUHEAD_EMU   dlpc350_emu binary
#   EMUHEAD_FRINGE  fringe binary or empty EMUHEAD_GROUPS check groups to run
#   EMUHEAD_GROUP_TIMEOUT seconds per group
export PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin
export HOME=/run LANG=C.UTF-8
R=/run/emuhead
SUMMARY=$R/summary
LOG=$R/guest.log
exec > >(tee -a $LOG > /dev/console) 2>&1

poweroff_now() {
	sync
	echo o > /proc/sysrq-trigger
	sleep 30
}
trap poweroff_now EXIT

t_start=$(cut -d' ' -f1 /proc/uptime)
now() { cut -d' ' -f1 /proc/uptime; }
say() { echo "emuhead-guest[$(now)]: $*"; }
result() { # PASS|FAIL name detail...
	local r=$1 n=$2
	shift 2
	echo "$r $n: $*" >> $SUMMARY
	say "$r $n: $*"
}
setup_fail() { # name detail: a setup step failed; the checks that need it cannot run
	result FAIL "setup.$1" "$2"
}
wait_for() { # seconds test-expression...: polls every 0.1 s
	local n=$(($1 * 10))
	shift
	while [ $n -gt 0 ]; do
		eval "$@" && return 0
		sleep 0.1
		n=$((n - 1))
	done
	return 1
}

: > $SUMMARY
# shellcheck disable=SC1090
. $R/run.env || { setup_fail env "cannot read $R/run.env"; exit 1; }
say "booted in ${t_start} s; kernel $(uname -r)"

# --- modules -------------------------------------------------------------------
mount -t configfs none /sys/kernel/config 2> /dev/null
t=$(now)
if modprobe -a configfs dummy_hcd libcomposite usb_f_hid usbhid hid-generic vimc vkms gpio-sim; then
	mount | grep -q ' /sys/kernel/config ' || mount -t configfs none /sys/kernel/config
	say "modules loaded in $(echo "$(now) $t" | awk '{print $1 - $2}') s"
else
	setup_fail modules "modprobe failed"
fi

# --- udev (libcamera only sees devices udev has initialised) --------------------------
t=$(now)
if /lib/systemd/systemd-udevd --daemon --resolve-names=never; then
	udevadm trigger --action=add --type=subsystems
	udevadm trigger --action=add --type=devices
	udevadm settle --timeout=60 || say "udevadm settle timed out"
	say "udev settled in $(echo "$(now) $t" | awk '{print $1 - $2}') s"
else
	setup_fail udev "systemd-udevd did not start"
fi

# --- gpio-sim: the projector's trigger outputs and the camera strobe ------------------
# line 0 proj-trig-out1 (projector TRIG_OUT_1 -> us), line 1 proj-trig-out2,
# line 2 cam-strobe (us -> camera), line 3 spare. The simulator drives an
# input by its "pull" attribute and shows an output in "value".
S=/sys/kernel/config/gpio-sim/emuhead
if mkdir -p $S/bank0 && echo 4 > $S/bank0/num_lines && echo emuhead-trigger > $S/bank0/label; then
	names=(proj-trig-out1 proj-trig-out2 cam-strobe spare)
	for i in 0 1 2 3; do
		mkdir -p $S/bank0/line$i && echo "${names[$i]}" > $S/bank0/line$i/name
	done
	echo 1 > $S/live
	chip=$(cat $S/bank0/chip_name)
	dev=$(cat $S/dev_name)
	sim=/sys/devices/platform/$dev/$chip
	export EMUHEAD_GPIO_CHIP=$chip EMUHEAD_GPIO_LABEL=emuhead-trigger EMUHEAD_GPIO_SIM=$sim
	export EMUHEAD_TRIG1_LINE=0 EMUHEAD_TRIG2_LINE=1 EMUHEAD_STROBE_LINE=2 EMUHEAD_SPARE_LINE=3
	wait_for 10 "[ -e /dev/$chip ]" || setup_fail gpio "/dev/$chip did not appear"
	say "gpio-sim: $chip ($dev), lines ${names[*]}"
else
	setup_fail gpio "cannot create the gpio-sim chip in configfs"
fi

# --- USB: a DLPC350 HID gadget on dummy_hcd ---------------------------------------------
G=/sys/kernel/config/usb_gadget/dlpc350
t=$(now)
usb_ok=0
if mkdir -p $G && cd $G; then
	echo 0x0451 > idVendor
	echo 0x6401 > idProduct
	echo 0x0200 > bcdUSB
	mkdir -p strings/0x409 configs/c.1 functions/hid.usb0
	echo "Texas Instruments" > strings/0x409/manufacturer
	echo "DLPC350 (emulated)" > strings/0x409/product
	echo "EMU0001" > strings/0x409/serialnumber
	echo 0 > functions/hid.usb0/protocol
	echo 0 > functions/hid.usb0/subclass
	echo 64 > functions/hid.usb0/report_length
	# Vendor page 0xFF00, one 64-byte input and one 64-byte output report,
	# no report IDs (as the DLPC350's).
	printf '\x06\x00\xff\x09\x01\xa1\x01\x15\x00\x26\xff\x00\x75\x08\x95\x40\x09\x01\x81\x02\x95\x40\x09\x01\x91\x02\xc0' \
		> functions/hid.usb0/report_desc
	ln -s functions/hid.usb0 configs/c.1/
	udc=$(ls /sys/class/udc | head -1)
	echo "$udc" > UDC
	cd /
	export EMUHEAD_GADGET=$G EMUHEAD_UDC=$udc
	if wait_for 20 "[ -c /dev/hidg0 ]" &&
		wait_for 30 "grep -qsx 6401 /sys/bus/usb/devices/*/idProduct"; then
		usb_ok=1
		udevadm settle --timeout=20
		say "USB gadget 0451:6401 on $udc enumerated in $(echo "$(now) $t" | awk '{print $1 - $2}') s"
	else
		setup_fail usb "the DLPC350 gadget did not enumerate on $udc"
	fi
else
	setup_fail usb "cannot create the gadget in configfs"
fi

# --- the DLPC350 emulator ---------------------------------------------------------------
export EMUHEAD_EMU_CTL=/run/dlpc350emu.ctl EMUHEAD_EMU_LOG=/run/dlpc350emu.log
if [ $usb_ok = 1 ]; then
	mkfifo $EMUHEAD_EMU_CTL
	"$EMUHEAD_EMU" --hidg /dev/hidg0 --ctl $EMUHEAD_EMU_CTL --log $EMUHEAD_EMU_LOG \
		--trig1 "$EMUHEAD_GPIO_SIM/sim_gpio$EMUHEAD_TRIG1_LINE/pull" \
		--trig2 "$EMUHEAD_GPIO_SIM/sim_gpio$EMUHEAD_TRIG2_LINE/pull" &
	export EMUHEAD_EMU_PID=$!
	sleep 0.5
	kill -0 $EMUHEAD_EMU_PID 2> /dev/null || setup_fail emulator "dlpc350_emu exited at start"
fi

# --- the checks --------------------------------------------------------------------------
say "devices: $(ls /dev/media* /dev/video* /dev/dri/card* /dev/gpiochip* /dev/hidraw* 2> /dev/null | tr '\n' ' ')"
for g in $EMUHEAD_GROUPS; do
	t=$(now)
	out=$R/check-$g.out
	timeout -k 5 "$EMUHEAD_GROUP_TIMEOUT" "$EMUHEAD_CHECKS" "$g" > "$out" 2>&1
	rc=$?
	grep -E '^(PASS|FAIL) ' "$out" >> $SUMMARY
	grep -E '^(PASS|FAIL|INFO) ' "$out" | sed 's/^/  /'
	dt=$(echo "$(now) $t" | awk '{printf "%.1f", $1 - $2}')
	if [ $rc = 124 ] || [ $rc = 137 ]; then
		result FAIL "$g" "timed out after $EMUHEAD_GROUP_TIMEOUT s"
	elif [ $rc != 0 ] && ! grep -q "^FAIL $g\." "$out"; then
		result FAIL "$g" "hw_checks $g exited with $rc (see check-$g.out)"
	elif ! grep -q "^PASS $g\." "$out" && ! grep -q "^FAIL $g\." "$out"; then
		result FAIL "$g" "hw_checks $g reported nothing"
	fi
	echo "TIME $g $dt" >> $R/times
done

# `fringe devices`: the real command lists the emulated head.
if [ -n "$EMUHEAD_FRINGE" ] && [ -x "$EMUHEAD_FRINGE" ]; then
	timeout -k 5 60 "$EMUHEAD_FRINGE" devices > $R/fringe-devices.out 2>&1
	rc=$?
	sed 's/^/  | /' $R/fringe-devices.out
	miss=
	grep -qi vimc $R/fringe-devices.out || miss="$miss camera(vimc)"
	grep -qiE 'Virtual|vkms' $R/fringe-devices.out || miss="$miss display(vkms)"
	grep -qiE 'dlpc|0451:6401' $R/fringe-devices.out || miss="$miss projector(DLPC350)"
	grep -qiE "$EMUHEAD_GPIO_CHIP|emuhead-trigger|gpio" $R/fringe-devices.out || miss="$miss gpio"
	if [ $rc = 0 ] && [ -z "$miss" ]; then
		result PASS fringe.devices "lists vimc, vkms, the DLPC350 and the gpio-sim chip"
	else
		result FAIL fringe.devices "exit $rc; missing:${miss:- none} (see fringe-devices.out)"
	fi
fi

[ -n "${EMUHEAD_EMU_PID:-}" ] && kill $EMUHEAD_EMU_PID 2> /dev/null
[ -f "$EMUHEAD_EMU_LOG" ] && cp "$EMUHEAD_EMU_LOG" $R/
pass=$(grep -c '^PASS ' $SUMMARY)
fail=$(grep -c '^FAIL ' $SUMMARY)
echo "SUMMARY $pass passed, $fail failed" >> $SUMMARY
say "done after $(now) s: $pass passed, $fail failed"
exit 0
