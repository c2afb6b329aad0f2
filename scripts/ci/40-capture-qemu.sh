#!/usr/bin/env bash
# Real-driver test of aam-capture: boots Debian's own kernel (linux-image package, downloaded
# and unpacked, not installed) under qemu-system-x86_64 without KVM, with a busybox initramfs
# that loads the vivid virtual camera and runs tests/capture/vivid_guest.sh: capture YUYV,
# NV12 and GREY through the kernel's V4L2 mmap streaming, check frame count, size and format,
# replay the recording. Takes about a minute (boot plus test 20-45 s on a busy 2-core machine).
# aam-capture and its shared libraries are bundled into the initramfs at their host paths.
set -euo pipefail
root=${1:?usage: 40-capture-qemu.sh REPO_ROOT}
program=${AAM_CAPTURE_PROGRAM:-$root/build/tools/aam-capture}
if [ ! -x "$program" ]; then
  echo "40-capture-qemu: $program not built (AAM_BUILD_CAPTURE off?); building it" >&2
  cmake -S "$root" -B "$root/build-capture-qemu" -G Ninja -DCMAKE_BUILD_TYPE=Release -DAAM_BUILD_TESTS=OFF > /dev/null
  cmake --build "$root/build-capture-qemu" --target aam-capture -j "$(nproc)"
  program=$root/build-capture-qemu/tools/aam-capture
fi
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
start=$(date +%s)

kver=$(bash "$root/tests/qemu/fetch-kernel.sh" amd64 "$work/kernel" drivers/media)
echo "40-capture-qemu: kernel $kver unpacked after $(( $(date +%s) - start )) s"
bash "$root/tests/qemu/make-initramfs.sh" --kernel-root "$work/kernel/root" \
  --module "vivid n_devs=1 node_types=0x1" \
  --bundle "$program:/usr/local/bin/aam-capture" \
  --run "$root/tests/capture/vivid_guest.sh" --out "$work/initrd.gz"
status=0
bash "$root/tests/qemu/run-vm.sh" --arch x86_64 --kernel "$work/kernel/root/boot/vmlinuz-$kver" \
  --initrd "$work/initrd.gz" --memory 1024 --timeout 300 --log "$work/vm.log" > /dev/null || status=$?
grep -E '^(CHECK|==|AAM-QEMU)' "$work/vm.log" || true
# The host reads the guest's manifests too: 10 rows each, in the asked format and size.
for spec in "yuyv YUYV" "nv12 NV12" "grey GREY"; do
  set -- $spec
  rows=$(awk -v dir="/tmp/$1" '$0 == "-- manifest " dir {on = 1; next} on && /^frame_/ {n++} on && /^(CHECK|==)/ {on = 0} END {print n + 0}' "$work/vm.log")
  good=$(awk -v dir="/tmp/$1" -v f="$2" -F, '$0 == "-- manifest " dir {on = 1; next} on && /^frame_/ && $4 == f && $5 == 320 && $6 == 180 {n++} on && /^(CHECK|==)/ {on = 0} END {print n + 0}' "$work/vm.log")
  if [ "$rows" -ne 10 ] || [ "$good" -ne 10 ]; then
    echo "40-capture-qemu: $2 manifest has $rows rows, $good of them 320x180 $2 (expected 10)" >&2
    status=1
  fi
done
if [ "$status" -ne 0 ]; then
  echo "40-capture-qemu: FAILED (status $status); guest log:" >&2
  tail -n 80 "$work/vm.log" >&2
  exit 1
fi
echo "40-capture-qemu: vivid capture passed in $(( $(date +%s) - start )) s"
