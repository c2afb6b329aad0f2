#!/usr/bin/env bash
# CI stage: the player's framebuffer output against the kernel's real vfb driver, booted under
# qemu-system-x86_64 with Debian's own kernel and a busybox initramfs (the reusable harness in
# tests/qemu/, from the capture work). The guest program tests/player/qemu/fb_probe.cpp shows
# frames on /dev/fb0 through the player, reads the device back and compares it byte for byte with
# a render into a file-backed framebuffer of the same layout: first vfb's 16-bit mode (red at bit
# 0, blue at bit 11), then, after reloading vfb, its 32-bit mode (red at bit 0, blue at bit 16).
# Needs the main build in build/ (scripts/test.sh makes it). One boot, about 10-20 s without KVM,
# plus the kernel download (apt-get download, cached in AAM_QEMU_CACHE) on the first run.
set -euo pipefail
root=$(cd "$1" && pwd)
harness=$root/tests/qemu
if [ ! -f "$harness/run-vm.sh" ] || [ ! -f "$harness/make-initramfs.sh" ] || [ ! -f "$harness/fetch-kernel.sh" ]; then
  echo "50-player-qemu: tests/qemu (the qemu harness) is not in this tree; stage not run" >&2
  exit 0
fi
probe=${AAM_PLAYER_FB_PROBE:-$root/build/tests/player_fb_probe}
[ -x "$probe" ] || { echo "50-player-qemu: $probe missing: build the project first (scripts/build.sh)" >&2; exit 1; }

cache=${AAM_QEMU_CACHE:-${TMPDIR:-/tmp}/aam-qemu-cache}/amd64
if ! ls "$cache"/root/boot/vmlinuz-* > /dev/null 2>&1; then
  bash "$harness/fetch-kernel.sh" amd64 "$cache" > /dev/null
fi
kroot=$cache/root
kernel=$(ls "$kroot"/boot/vmlinuz-* | head -n 1)
kver=$(ls "$kroot/lib/modules" | head -n 1)
vfb_ko=$(find "$kroot/lib/modules/$kver" -name 'vfb.ko*' | head -n 1)
[ -n "$vfb_ko" ] || { echo "50-player-qemu: no vfb module in kernel $kver" >&2; exit 1; }

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
# vfb as a module ignores video=; its mode comes from module parameters. The second run reloads
# it in 32-bit mode. fbcon is kept off the framebuffer (fbcon=map:9 and unbinding) so nothing
# draws over the test.
cat > "$work/guest.sh" <<'GUEST'
for vt in /sys/class/vtconsole/vtcon*/bind; do [ -e "$vt" ] && echo 0 > "$vt" 2>/dev/null; done
status=0
/usr/local/bin/player_fb_probe /dev/fb0 || status=1
rmmod vfb || status=1
insmod /modules/vfb.ko vfb_enable=1 videomemorysize=307200 mode_option=320x240-32 || status=1
[ -e /dev/fb0 ] || { sleep 1; }
/usr/local/bin/player_fb_probe /dev/fb0 || status=1
exit $status
GUEST
bash "$harness/make-initramfs.sh" --kernel-root "$kroot" --out "$work/initrd.gz" --run "$work/guest.sh" \
  --module "vfb vfb_enable=1 videomemorysize=153600 mode_option=320x240-16" \
  --bundle "$probe:/usr/local/bin/player_fb_probe"
set +e
bash "$harness/run-vm.sh" --arch x86_64 --kernel "$kernel" --initrd "$work/initrd.gz" --log "$work/vm.log" \
  --timeout 240 --append "fbcon=map:9" -- -vga none > /dev/null
status=$?
set -e
grep -E '^PLAYER-QEMU|^aam-play|AAM-QEMU' "$work/vm.log" || true
passes=$(grep -c '^PLAYER-QEMU PASS' "$work/vm.log" || true)
if [ "$status" -ne 0 ] || [ "$passes" -ne 2 ]; then
  echo "50-player-qemu: FAILED (guest status $status, $passes of 2 probe runs passed); guest log:" >&2
  tail -n 40 "$work/vm.log" >&2
  exit 1
fi
echo "50-player-qemu: vfb 16 and 32 bpp match the file renders"
