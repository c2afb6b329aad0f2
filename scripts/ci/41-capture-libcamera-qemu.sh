#!/usr/bin/env bash
# Real-camera test of the libcamera path: Debian's kernel under qemu-system-x86_64 (no KVM)
# with vimc, the kernel's virtual media-controller camera, which libcamera 0.0.3 has a
# pipeline handler (and an IPA) for. Debian's kernel config leaves vimc off, so it is built
# out of tree from Debian's linux-source against the matching linux-headers
# (tests/qemu/build-module.sh) and cached, like the kernel itself, in AAM_QEMU_CACHE
# (default ${TMPDIR:-/tmp}/aam-qemu-cache): a fresh machine builds it, later runs reuse it.
# The guest runs tests/capture/vimc_guest.sh with aam-capture, aam-track (and a model trained
# here from data/video/franck), libcamera, its vimc IPA and Debian's systemd-udevd (libcamera
# lists only devices udev has initialised; the udev package is downloaded and unpacked, not
# installed). Only x86_64: see docs/capture.md for why not aarch64.
# Needs the Release build in build/ (aam-capture and aam-track with libcamera, aam).
# Time on this 2-core machine, busy: 131 s on a fresh machine after stage 40 fetched the kernel
# (vimc build 44 s, udev, model and initramfs 22 s, boot and test 60 s), 55-70 s with the cache;
# the stage prints its own.
set -euo pipefail
root=$(cd "${1:?usage: 41-capture-libcamera-qemu.sh REPO_ROOT}" && pwd)
qemu_dir=$root/tests/qemu
start=$(date +%s)
elapsed() { echo "$(( $(date +%s) - start )) s"; }
capture=${AAM_CAPTURE_PROGRAM:-$root/build/tools/aam-capture}
track=${AAM_TRACK_PROGRAM:-$root/build/tools/aam-track}
aam=${AAM_PROGRAM:-$root/build/tools/aam}
for p in "$capture" "$track" "$aam"; do
  [ -x "$p" ] || { echo "41-capture-libcamera-qemu: $p missing: build the project first" >&2; exit 1; }
done
listing=$("$capture" --list 2>&1 || true)  # no V4L2 device here: it may exit 1
if grep -q '^libcamera: not built in' <<< "$listing"; then
  echo "41-capture-libcamera-qemu: $capture has no libcamera (libcamera-dev missing at build time?)" >&2
  exit 1
fi
lib=/usr/lib/x86_64-linux-gnu
ipa_files=("$lib/libcamera/ipa_vimc.so" "$lib/libcamera/ipa_vimc.so.sign" "$lib/libcamera/vimc_ipa_proxy"
           /usr/share/libcamera/ipa/vimc/vimc.conf)
for f in "${ipa_files[@]}"; do
  [ -e "$f" ] || { echo "41-capture-libcamera-qemu: $f missing (install libcamera-ipa, scripts/deps/capture.txt)" >&2; exit 1; }
done

cache=${AAM_QEMU_CACHE:-${TMPDIR:-/tmp}/aam-qemu-cache}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

# The same kernel (and cache folder) as the vivid stage 40-capture-qemu.sh: downloaded once.
kver=$(bash "$qemu_dir/fetch-kernel.sh" amd64 "$cache/capture-amd64" drivers/media)
kroot=$cache/capture-amd64/root
vimc=$(bash "$qemu_dir/build-module.sh" "$kroot" drivers/media/test-drivers/vimc CONFIG_VIDEO_VIMC "$cache/modules")
echo "41-capture-libcamera-qemu: kernel $kver and vimc ready ($(elapsed) so far)"
# systemd-udevd is udevadm under another name; its package's version need not match the host's.
udev=$cache/udev-amd64
if [ ! -x "$udev/root/bin/udevadm" ]; then
  rm -rf "$udev"
  bash "$qemu_dir/fetch-debs.sh" amd64 "$udev" udev
fi
"$aam" train "$root/data/video/franck/train" --color --mesh "$root/data/video/franck/triangles.txt" -o "$work/model.aam" -q > "$work/train.log" ||
  { cat "$work/train.log" >&2; exit 1; }

# Uncompressed: aam-track's OpenCV brings about 190 MB of libraries (imgcodecs pulls in GDAL),
# which gzip -1 takes about 10 s to pack and the emulated guest longer to unpack.
bundles=(--bundle "$capture:/usr/local/bin/aam-capture" --bundle "$track:/usr/local/bin/aam-track"
         --bundle "$udev/root/bin/udevadm:/bin/udevadm" --bundle "$udev/root/bin/udevadm:/lib/systemd/systemd-udevd"
         --bundle "$lib/libcamera/ipa_vimc.so:$lib/libcamera/ipa_vimc.so"
         --bundle "$lib/libcamera/vimc_ipa_proxy:$lib/libcamera/vimc_ipa_proxy"
         --file "$lib/libcamera/ipa_vimc.so.sign:$lib/libcamera/ipa_vimc.so.sign"
         --file /usr/share/libcamera/ipa/vimc/vimc.conf:/usr/share/libcamera/ipa/vimc/vimc.conf
         --file "$work/model.aam:/test/model.aam")
# vimc's dependencies are Debian's own modules (modprobe orders them); vimc itself comes last.
bash "$qemu_dir/make-initramfs.sh" --no-compress --kernel-root "$kroot" --out "$work/initrd.cpio" \
  --module v4l2_tpg --module videobuf2_vmalloc --module videobuf2_dma_contig --module videobuf2_v4l2 \
  --module-file "$vimc" "${bundles[@]}" --run "$root/tests/capture/vimc_guest.sh"
echo "41-capture-libcamera-qemu: initramfs ready ($(elapsed) so far); booting"
set +e
bash "$qemu_dir/run-vm.sh" --arch x86_64 --kernel "$kroot/boot/vmlinuz-$kver" --initrd "$work/initrd.cpio" \
  --memory 1536 --timeout 300 --log "$work/vm.log" > /dev/null
status=$?
set -e
grep -E '^(CHECK|AAM-QEMU|aam-capture: (warning|error)|aam-track: [0-9]+ frames|  )' "$work/vm.log" || true
# Every check must have run (a guest that stops early prints fewer), and none failed.
expected=$(grep -c '^check ' "$root/tests/capture/vimc_guest.sh")
passed=$(grep -c '^CHECK ok ' "$work/vm.log" || true)
if [ "$status" -ne 0 ] || [ "$passed" -ne "$expected" ] || ! grep -q '^AAM-QEMU-CHECKS failed=0$' "$work/vm.log"; then
  echo "41-capture-libcamera-qemu: FAILED (guest status $status, $passed of $expected checks passed); end of the guest log:" >&2
  tail -n 60 "$work/vm.log" >&2
  exit 1
fi
echo "41-capture-libcamera-qemu: vimc through libcamera passed, $passed checks, in $(elapsed)"
