#!/usr/bin/env bash
# Prepares the emulated-head guest once and caches it in OUT (default
# build/emulated-head/guest):
#   - Debian's kernel for this bookworm machine, pinned to one version
#     (GUEST_KVER / GUEST_PKGVER), fetched with apt-get download;
#   - the modules Debian does not ship (vimc, gpio-sim, vkms) built out of
#     tree from the matching linux-source against the matching
#     linux-headers (installed by platform/packages/emulated-head.txt);
#   - a modules tree (stock + extra, depmod'ed) the guest binds over
#     /lib/modules;
#   - a busybox initramfs that mounts this machine's root read-only over 9p
#     and switch_root's into it (see init).
# Re-running is cheap: each step is skipped when its output exists and was
# made by the same inputs (stamp files). Fails loudly, never skips.
#
# Usage: prepare.sh [OUT]
set -euo pipefail

GUEST_KVER=${GUEST_KVER:-6.1.0-58-amd64}
GUEST_PKGVER=${GUEST_PKGVER:-6.1.194-1}
SRC_PKG=linux-source-6.1
IMG_PKG=linux-image-$GUEST_KVER
HDR_DIR=/usr/src/linux-headers-$GUEST_KVER

here=$(cd "$(dirname "$0")" && pwd)
OUT=${1:-build/emulated-head/guest}
mkdir -p "$OUT"
OUT=$(cd "$OUT" && pwd)
t0=$(date +%s.%N)

die() {
	echo "emulated-head: prepare: $*" >&2
	echo "emulated-head: prepare: the guest cannot be prepared; the emulated-head run FAILS (it is not skipped)" >&2
	exit 1
}
step() { printf 'emulated-head: prepare: %-28s %s\n' "$1" "$2"; }
elapsed() { echo "$(date +%s.%N) $1" | awk '{printf "%.1f s", $1 - $2}'; }

# --- tools -------------------------------------------------------------------
for tool in apt-get dpkg-deb depmod modprobe cpio gzip xz make gcc qemu-system-x86_64; do
	command -v $tool > /dev/null || die "missing tool '$tool' (install platform/packages/emulated-head.txt: platform/deps.sh emulated-head)"
done
BUSYBOX=/bin/busybox
file_static() { ! ldd "$1" > /dev/null 2>&1; }
[ -x $BUSYBOX ] && file_static $BUSYBOX || die "$BUSYBOX is missing or not static (package busybox-static)"
[ -f "$HDR_DIR/Makefile" ] || die "kernel headers $HDR_DIR missing (package linux-headers-$GUEST_KVER, in platform/packages/emulated-head.txt)"

# --- 1. the pinned packages ------------------------------------------------------
debs=$OUT/debs
mkdir -p "$debs"
fetch() { # package -> path of its .deb in $debs
	local pkg=$1 f
	f=$(ls "$debs/${pkg}_${GUEST_PKGVER}_"*.deb 2> /dev/null | head -1 || true)
	if [ -z "$f" ]; then
		if ! (cd "$debs" && apt-get download -q "$pkg=$GUEST_PKGVER" > "$debs/apt-$pkg.log" 2>&1); then
			sed 's/^/    /' "$debs/apt-$pkg.log" >&2
			local have
			have=$(apt-cache madison "$pkg" 2> /dev/null | awk '{print $3}' | tr '\n' ' ')
			die "apt-get download $pkg=$GUEST_PKGVER failed (package source unreachable, or the pinned version is gone: available: ${have:-none}; run apt-get update, or set GUEST_KVER/GUEST_PKGVER and the linux-headers line of platform/packages/emulated-head.txt together)"
		fi
		f=$(ls "$debs/${pkg}_${GUEST_PKGVER}_"*.deb 2> /dev/null | head -1 || true)
		[ -n "$f" ] || die "apt-get download $pkg=$GUEST_PKGVER produced no .deb"
	fi
	echo "$f"
}
t=$(date +%s.%N)
img_deb=$(fetch "$IMG_PKG")
src_deb=$(fetch "$SRC_PKG")
hdr_ver=$(dpkg-query -W -f='${Version}' "linux-headers-$GUEST_KVER" 2> /dev/null || true)
[ "$hdr_ver" = "$GUEST_PKGVER" ] || die "linux-headers-$GUEST_KVER is version '${hdr_ver:-none}', the guest kernel is $GUEST_PKGVER: they must match"
step "packages" "$(basename "$img_deb") $(basename "$src_deb") ($(elapsed $t))"

# --- 2. kernel image and stock modules -----------------------------------------
kimg=$OUT/kernel
if [ "$(cat "$kimg/.stamp" 2> /dev/null)" != "$GUEST_PKGVER" ]; then
	t=$(date +%s.%N)
	rm -rf "$kimg" && mkdir -p "$kimg"
	dpkg-deb -x "$img_deb" "$kimg"
	[ -f "$kimg/boot/vmlinuz-$GUEST_KVER" ] || die "no boot/vmlinuz-$GUEST_KVER in $img_deb"
	echo "$GUEST_PKGVER" > "$kimg/.stamp"
	step "kernel" "unpacked ($(elapsed $t))"
else
	step "kernel" "cached"
fi

# --- 3. the missing modules, out of tree -----------------------------------------
# From the source tarball only what the three drivers need (xz must still be
# read whole: about 10 s).
mods=$OUT/modules-src
mod_stamp="$GUEST_PKGVER $(cat "$here/prepare.sh" | md5sum | cut -c1-12)"
if [ "$(cat "$mods/.stamp" 2> /dev/null)" != "$mod_stamp" ]; then
	t=$(date +%s.%N)
	rm -rf "$mods" && mkdir -p "$mods/tree"
	dpkg-deb --fsys-tarfile "$src_deb" | tar -xO ./usr/src/$SRC_PKG.tar.xz | tar -xJ -C "$mods/tree" \
		$SRC_PKG/drivers/media/test-drivers/vimc \
		$SRC_PKG/drivers/gpu/drm/vkms \
		$SRC_PKG/drivers/gpio/gpio-sim.c \
		$SRC_PKG/drivers/gpio/gpiolib.h \
		$SRC_PKG/kernel/irq/irq_sim.c ||
		die "extracting the drivers from $SRC_PKG.tar.xz failed"
	s=$mods/tree/$SRC_PKG
	step "source" "extracted ($(elapsed $t))"

	t=$(date +%s.%N)
	# vimc, vkms: their own Kbuild files, with the option switched on.
	mkdir -p "$mods/vimc" "$mods/vkms" "$mods/gpio-sim"
	cp "$s"/drivers/media/test-drivers/vimc/* "$mods/vimc/"
	cp "$s"/drivers/gpu/drm/vkms/* "$mods/vkms/"
	# gpio-sim needs the IRQ simulator, which Debian does not build either:
	# bundle irq_sim.c into the module. irq_sim.c calls
	# handle_simple_irq(irq_to_desc(irq)), and irq_to_desc is not exported;
	# generic_handle_irq(irq) is, and dispatches to the same
	# handle_simple_irq the sim domain installs (test-only change).
	cp "$s"/drivers/gpio/gpio-sim.c "$mods/gpio-sim/gpio-sim-main.c"
	cp "$s"/drivers/gpio/gpiolib.h "$mods/gpio-sim/"
	cp "$s"/kernel/irq/irq_sim.c "$mods/gpio-sim/"
	grep -q 'handle_simple_irq(irq_to_desc(' "$mods/gpio-sim/irq_sim.c" ||
		die "irq_sim.c of $GUEST_PKGVER no longer calls handle_simple_irq(irq_to_desc(...)): revisit the patch"
	sed -i 's/handle_simple_irq(irq_to_desc(\([^)]*\)))/generic_handle_irq(\1)/' "$mods/gpio-sim/irq_sim.c"
	grep -q 'generic_handle_irq(' "$mods/gpio-sim/irq_sim.c" || die "patching irq_sim.c failed"
	printf 'gpio-sim-y := gpio-sim-main.o irq_sim.o\nobj-m += gpio-sim.o\n' > "$mods/gpio-sim/Kbuild"
	log=$mods/build.log
	: > "$log"
	for m in "vimc CONFIG_VIDEO_VIMC=m" "vkms CONFIG_DRM_VKMS=m" "gpio-sim"; do
		set -- $m
		make -C "$HDR_DIR" M="$mods/$1" ${2:-} -j2 modules >> "$log" 2>&1 ||
			{ tail -30 "$log" >&2; die "building module $1 failed (log: $log)"; }
	done
	for ko in vimc/vimc.ko vkms/vkms.ko gpio-sim/gpio-sim.ko; do
		[ -f "$mods/$ko" ] || die "module $ko was not built (log: $log)"
	done
	echo "$mod_stamp" > "$mods/.stamp"
	step "modules" "vimc vkms gpio-sim built ($(elapsed $t))"
else
	step "modules" "cached"
fi

# --- 4. the guest's modules tree ---------------------------------------------------
# Stock tree (hard links into the unpacked kernel) plus extra/, depmod'ed.
modroot=$OUT/modroot
if [ "$(cat "$modroot/.stamp" 2> /dev/null)" != "$(cat "$mods/.stamp")" ]; then
	t=$(date +%s.%N)
	rm -rf "$modroot" && mkdir -p "$modroot/lib/modules"
	cp -al "$kimg/lib/modules/$GUEST_KVER" "$modroot/lib/modules/"
	mkdir -p "$modroot/lib/modules/$GUEST_KVER/extra"
	cp "$mods"/vimc/vimc.ko "$mods"/vkms/vkms.ko "$mods"/gpio-sim/gpio-sim.ko "$modroot/lib/modules/$GUEST_KVER/extra/"
	depmod -b "$modroot" "$GUEST_KVER" || die "depmod failed"
	for m in vimc vkms gpio-sim dummy_hcd usb_f_hid libcomposite usbhid hid-generic; do
		modprobe -d "$modroot" -S "$GUEST_KVER" --show-depends "$m" > /dev/null ||
			die "module $m does not resolve in the guest tree"
	done
	cp "$mods/.stamp" "$modroot/.stamp"
	step "modules tree" "depmod done ($(elapsed $t))"
else
	step "modules tree" "cached"
fi

# --- 5. the initramfs ---------------------------------------------------------------
initrd=$OUT/initrd.img
t=$(date +%s.%N)
ir=$OUT/initramfs
rm -rf "$ir" && mkdir -p "$ir"/{bin,dev,proc,sys,host,lib/modules}
cp $BUSYBOX "$ir/bin/busybox"
for a in sh mount umount mkdir insmod switch_root sleep cat echo poweroff ls; do
	ln -s busybox "$ir/bin/$a"
done
# The virtio transport and 9p, in dependency order (modprobe computes it).
modprobe -d "$modroot" -S "$GUEST_KVER" --show-depends -a virtio_pci 9pnet_virtio 9p |
	awk '$1 == "insmod" { print $2 }' | awk '!seen[$0]++' > "$ir/modules.order.tmp"
[ -s "$ir/modules.order.tmp" ] || die "could not resolve the virtio/9p modules"
: > "$ir/modules.order"
while read -r ko; do
	cp "$ko" "$ir/lib/modules/"
	echo "/lib/modules/$(basename "$ko")" >> "$ir/modules.order"
done < "$ir/modules.order.tmp"
rm "$ir/modules.order.tmp"
cp "$here/init" "$ir/init"
chmod 755 "$ir/init"
(cd "$ir" && find . | cpio -o -H newc --quiet | gzip -6) > "$initrd.tmp"
mv "$initrd.tmp" "$initrd"
step "initramfs" "$(du -k "$initrd" | cut -f1) KiB, $(wc -l < "$ir/modules.order") modules ($(elapsed $t))"

# --- 6. what run.sh reads ---------------------------------------------------------------
cat > "$OUT/guest.env.tmp" << EOF
GUEST_KVER=$GUEST_KVER
GUEST_PKGVER=$GUEST_PKGVER
GUEST_KERNEL=$kimg/boot/vmlinuz-$GUEST_KVER
GUEST_INITRD=$initrd
GUEST_MODULES=modroot/lib/modules
EOF
mv "$OUT/guest.env.tmp" "$OUT/guest.env"
step "ready" "$OUT/guest.env (total $(elapsed $t0))"
