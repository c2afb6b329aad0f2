#!/usr/bin/env bash
# Real-driver test of aam-capture: boots Debian's own kernel (linux-image package, downloaded
# with `apt-get download` and unpacked, not installed) under qemu without KVM, with a busybox
# initramfs that loads the vivid virtual camera and runs tests/capture/vivid_guest.sh: capture
# YUYV, NV12 and GREY through the kernel's V4L2 mmap streaming, check frame count, size and
# format, replay the recording. The host then re-reads the guest's manifests from the log.
#   x86_64:  the Release build's aam-capture with its shared libraries (ldd).
#   aarch64: aam-capture cross-built with g++-aarch64-linux-gnu against a sysroot of Debian arm64
#            packages, booted under qemu-system-aarch64 -cpu cortex-a53 (about 2 minutes; the whole
#            CI then takes about 20 of its 30 minutes on 2 cores). AAM_CAPTURE_QEMU_AARCH64=0 skips it.
# Last, the recording reader's libFuzzer target (capture/fuzz/fuzz_recording.cpp, clang with
# ASan+UBSan, from the fuzz stages' shared build, tests/fuzz/build.sh) runs for
# AAM_CAPTURE_FUZZ_SECONDS (default 10; 0 skips) from the fixtures.
# Whole stage: about 3 minutes on 2 quiet cores (x86_64 30 s, aarch64 2 min, fuzzing 45 s),
# about 7 minutes when the machine is busy.
set -euo pipefail
root=${1:?usage: 40-capture-qemu.sh REPO_ROOT}
qemu_dir=$root/tests/qemu
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
start=$(date +%s)
elapsed() { echo "$(( $(date +%s) - start )) s"; }

# Reads the guest log: every check passed, and each format's manifest has 10 rows of 320x180.
check_log() {  # LOG ARCH
  local log=$1 arch=$2 failed=0 rows good
  grep -E '^(CHECK|AAM-QEMU)' "$log" || true
  grep -q '^AAM-QEMU-CHECKS failed=0$' "$log" || failed=1
  for spec in "yuyv YUYV" "nv12 NV12" "grey GREY"; do
    set -- $spec
    rows=$(awk -v dir="/tmp/$1" '$0 == "-- manifest " dir {on = 1; next} on && /^frame_/ {n++} on && /^(CHECK|==)/ {on = 0} END {print n + 0}' "$log")
    good=$(awk -v dir="/tmp/$1" -v f="$2" -F, '$0 == "-- manifest " dir {on = 1; next} on && /^frame_/ && $4 == f && $5 == 320 && $6 == 180 {n++} on && /^(CHECK|==)/ {on = 0} END {print n + 0}' "$log")
    if [ "$rows" -ne 10 ] || [ "$good" -ne 10 ]; then
      echo "40-capture-qemu: $arch: $2 manifest has $rows rows, $good of them 320x180 $2 (expected 10)" >&2
      failed=1
    fi
  done
  if [ "$failed" -ne 0 ]; then
    echo "40-capture-qemu: $arch FAILED; end of the guest log:" >&2
    tail -n 60 "$log" >&2
    return 1
  fi
  echo "40-capture-qemu: $arch vivid capture passed ($(elapsed) so far)"
}

run_guest() {  # ARCH KERNEL INITRD LOG
  bash "$qemu_dir/run-vm.sh" --arch "$1" --kernel "$2" --initrd "$3" --memory 1024 --timeout 300 --log "$4" > /dev/null || true
  check_log "$4" "$1"
}

x86_64() {
  local program=${AAM_CAPTURE_PROGRAM:-$root/build/tools/aam-capture}
  if [ ! -x "$program" ]; then
    echo "40-capture-qemu: $program not built; building it" >&2
    cmake -S "$root" -B "$work/build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DAAM_BUILD_TESTS=OFF > /dev/null
    cmake --build "$work/build" --target aam-capture -j "$(nproc)"
    program=$work/build/tools/aam-capture
  fi
  # Kept in the qemu cache, where the libcamera stage (41-capture-libcamera-qemu.sh) finds it.
  local kdir=${AAM_QEMU_CACHE:-${TMPDIR:-/tmp}/aam-qemu-cache}/capture-amd64 kver
  kver=$(bash "$qemu_dir/fetch-kernel.sh" amd64 "$kdir" drivers/media)
  bash "$qemu_dir/make-initramfs.sh" --kernel-root "$kdir/root" \
    --module "vivid n_devs=1 node_types=0x1" --bundle "$program:/usr/local/bin/aam-capture" \
    --run "$root/tests/capture/vivid_guest.sh" --out "$work/initrd-amd64.gz"
  run_guest x86_64 "$kdir/root/boot/vmlinuz-$kver" "$work/initrd-amd64.gz" "$work/vm-x86_64.log"
}

aarch64() {
  export AAM_QEMU_APT_DIR=$work/apt-arm64  # one private arm64 apt state for both downloads
  local sysroot=$work/sysroot-arm64/root kver
  # OpenCV core+imgproc and what they load, zlib, the headers, and the guest's busybox.
  bash "$qemu_dir/fetch-debs.sh" arm64 "$work/sysroot-arm64" \
    libopencv-core-dev libopencv-core406 libopencv-imgproc-dev libopencv-imgproc406 zlib1g zlib1g-dev \
    libglx0 libglvnd0 libx11-6 libxcb1 libxau6 libxdmcp6 libbsd0 libmd0 liblapack3 libblas3 libgfortran5 \
    libtbb12 libstb-dev libcli11-dev busybox-static
  kver=$(bash "$qemu_dir/fetch-kernel.sh" arm64 "$work/kernel-arm64" drivers/media)
  echo "40-capture-qemu: arm64 sysroot and kernel $kver ready ($(elapsed) so far)"
  cmake -S "$root" -B "$work/build-arm64" -G Ninja -DCMAKE_BUILD_TYPE=Release \
    -DCMAKE_TOOLCHAIN_FILE="$qemu_dir/toolchain-aarch64.cmake" -DAAM_SYSROOT="$sysroot" \
    -DAAM_BUILD_DESKTOP=OFF -DAAM_BUILD_TESTS=OFF > "$work/cmake-arm64.log" || { cat "$work/cmake-arm64.log" >&2; return 1; }
  cmake --build "$work/build-arm64" --target aam-capture -j "$(nproc)"
  echo "40-capture-qemu: aam-capture cross-built for aarch64 ($(elapsed) so far)"
  bash "$qemu_dir/make-initramfs.sh" --kernel-root "$work/kernel-arm64/root" --busybox "$sysroot/bin/busybox" \
    --module "vivid n_devs=1 node_types=0x1" --bundle "$work/build-arm64/tools/aam-capture:/usr/local/bin/aam-capture" \
    --lib-path "$sysroot/usr/lib/aarch64-linux-gnu:$sysroot/lib/aarch64-linux-gnu:/usr/aarch64-linux-gnu/lib" \
    --run "$root/tests/capture/vivid_guest.sh" --out "$work/initrd-arm64.gz"
  run_guest aarch64 "$work/kernel-arm64/root/boot/vmlinuz-$kver" "$work/initrd-arm64.gz" "$work/vm-aarch64.log"
}

fuzz() {
  local seconds=${AAM_CAPTURE_FUZZ_SECONDS:-10}
  local bin
  bin=$(bash "$root/tests/fuzz/build.sh" "$root" fuzz_recording)  # the fuzz stages' shared build
  mkdir -p "$work/corpus"
  cp "$root"/tests/capture/fixtures/*.aamrec "$work/corpus/"
  echo "40-capture-qemu: fuzzing recordings for $seconds s"
  ASAN_OPTIONS=detect_leaks=1 "$bin/fuzz_recording" -max_total_time="$seconds" -max_len=200000 \
    -artifact_prefix="$work/fuzz-" "$work/corpus" 2>&1 | grep -E "^Done |ERROR|SUMMARY" || true
  if ls "$work"/fuzz-* > /dev/null 2>&1; then
    echo "40-capture-qemu: the recording fuzzer found a failing input: $(ls "$work"/fuzz-*)" >&2
    return 1
  fi
}

x86_64
if [ "${AAM_CAPTURE_QEMU_AARCH64:-1}" != 0 ]; then
  aarch64
fi
if [ "${AAM_CAPTURE_FUZZ_SECONDS:-10}" != 0 ]; then
  fuzz
fi
echo "40-capture-qemu: all passed in $(elapsed)"
