#!/usr/bin/env bash
# CI stage: the player's display outputs against real kernel drivers, booted under
# qemu-system-x86_64 (no KVM needed) with Debian's own kernel and a busybox initramfs, using the
# reusable harness in tests/qemu/ (fetch-kernel.sh, make-initramfs.sh, run-vm.sh).
#  - fbdev: the kernel's vfb as /dev/fb0, first in its 16-bit mode (red at bit 0, blue at bit 11),
#    then reloaded in its 32-bit mode (red at bit 0, blue at bit 16). tests/player/qemu/fb_probe.cpp
#    shows frames through the player, reads the device back and compares it byte for byte with a
#    render into a file-backed framebuffer of the same layout, for every frame format, rotation
#    and byte order, and runs the frame loop with a script at 30 fps.
#  - DRM/KMS: vkms as /dev/dri/card0 (Debian's kernel has vkms off: it is built here out of tree
#    from linux-source against the matching linux-headers, once, and cached).
#    tests/player/qemu/drm_probe.cpp plays frames with page flips, then reads the buffer the CRTC
#    scans out back through the kernel and compares it with a file render of the last frame.
# Needs the main build in build/ (scripts/test.sh makes it). One boot of about 25 s; the first
# run also downloads the kernel, its headers and sources (apt-get download) and builds vkms
# (about 1.5 minutes), cached in AAM_QEMU_CACHE.
set -euo pipefail
root=$(cd "$1" && pwd)
harness=$root/tests/qemu
if [ ! -f "$harness/run-vm.sh" ] || [ ! -f "$harness/make-initramfs.sh" ] || [ ! -f "$harness/fetch-kernel.sh" ]; then
  echo "50-player-qemu: tests/qemu (the qemu harness) is not in this tree; stage not run" >&2
  exit 0
fi
fb_probe=${AAM_PLAYER_FB_PROBE:-$root/build/tests/player_fb_probe}
drm_probe=${AAM_PLAYER_DRM_PROBE:-$root/build/tests/player_drm_probe}
for p in "$fb_probe" "$drm_probe"; do
  [ -x "$p" ] || { echo "50-player-qemu: $p missing: build the project first (with libdrm-dev)" >&2; exit 1; }
done

cache=${AAM_QEMU_CACHE:-${TMPDIR:-/tmp}/aam-qemu-cache}/player-amd64
# Only the display drivers' part of the module tree (vfb, drm and their helpers). A cache that
# holds the kernel apt names now is used as it is; a newer kernel replaces it.
bash "$harness/fetch-kernel.sh" amd64 "$cache" drivers/video drivers/gpu drivers/i2c > /dev/null
kroot=$cache/root
kernel=$(ls "$kroot"/boot/vmlinuz-* | head -n 1)
kver=$(ls "$kroot/lib/modules" | head -n 1)  # e.g. 6.1.0-58-amd64
# -print -quit, not a pipe into grep -q: under pipefail a find still writing when grep exits fails.
[ -n "$(find "$kroot/lib/modules/$kver" -name 'vfb.ko*' -print -quit)" ] ||
  { echo "50-player-qemu: no vfb module in $kver" >&2; exit 1; }

# vkms, built once per kernel version against Debian's headers for it (tests/qemu/build-module.sh,
# shared with the libcamera stage's vimc: the source at the kernel package's own version).
vkms_ko=$(bash "$harness/build-module.sh" "$kroot" drivers/gpu/drm/vkms CONFIG_DRM_VKMS "$cache")

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
# vfb as a module ignores video=; its mode comes from module parameters, and the second fbdev
# run reloads it in 32-bit mode. drm_kms_helper without fbdev emulation keeps vfb /dev/fb0;
# fbcon stays off the framebuffer (fbcon=map:9, and unbound) so nothing draws over the test.
cat > "$work/guest.sh" <<'GUEST'
echo  # the console's first line starts with terminal escapes
for vt in /sys/class/vtconsole/vtcon*/bind; do [ -e "$vt" ] && echo 0 > "$vt" 2>/dev/null; done
status=0
/usr/local/bin/player_fb_probe /dev/fb0 || status=1
rmmod vfb || status=1
insmod /modules/vfb.ko vfb_enable=1 videomemorysize=307200 mode_option=320x240-32 || status=1
/usr/local/bin/player_fb_probe /dev/fb0 || status=1
/usr/local/bin/player_drm_probe /dev/dri/card0 || status=1
exit $status
GUEST
bash "$harness/make-initramfs.sh" --kernel-root "$kroot" --out "$work/initrd.gz" --run "$work/guest.sh" \
  --module "vfb vfb_enable=1 videomemorysize=153600 mode_option=320x240-16" \
  --module "drm_shmem_helper" --module "drm_kms_helper fbdev_emulation=0" --module-file "$vkms_ko" \
  --bundle "$fb_probe:/usr/local/bin/player_fb_probe" --bundle "$drm_probe:/usr/local/bin/player_drm_probe"
set +e
bash "$harness/run-vm.sh" --arch x86_64 --kernel "$kernel" --initrd "$work/initrd.gz" --log "$work/vm.log" \
  --timeout 240 --append "fbcon=map:9" -- -vga none > /dev/null
status=$?
set -e
grep -E '^PLAYER-QEMU|^aam-play|AAM-QEMU' "$work/vm.log" || true
fb_passes=$(grep -c '^PLAYER-QEMU PASS' "$work/vm.log" || true)
drm_passes=$(grep -c '^PLAYER-QEMU-DRM PASS' "$work/vm.log" || true)
if [ "$status" -ne 0 ] || [ "$fb_passes" -ne 2 ] || [ "$drm_passes" -ne 2 ]; then
  echo "50-player-qemu: FAILED (guest status $status; fbdev $fb_passes of 2, DRM $drm_passes of 2 passed); guest log:" >&2
  tail -n 40 "$work/vm.log" >&2
  exit 1
fi
echo "50-player-qemu: vfb (16 and 32 bpp) and vkms show exactly the file renders"
