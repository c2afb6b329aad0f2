#!/usr/bin/env bash
# Instructions a tracked frame of aam-track costs on aarch64: aam-track cross-built with
# g++-aarch64-linux-gnu against a sysroot of Debian arm64 packages (OpenCV core, imgproc,
# imgcodecs, liblo, ... unpacked by tests/qemu/fetch-debs.sh, never installed through dpkg),
# run under qemu-aarch64 with the instruction-counting plugin (tests/qemu/insn_count.c) on the
# franck clip (360x288, decoded to Y4M by ffmpeg) with a colour model of its training frames.
#   (count for 1+N frames - count for 1 frame) / N   a tracked frame: Y4M reading and
#                                                    conversion, the fit from the previous frame
#   count for 1 frame - count for 0 frames           the first frame: its automatic start
#   count for 0 frames (a Y4M of its header only)    start-up: loading the model, the fitter
# The same counts of the native x86-64 build under valgrind --tool=callgrind follow for
# comparison (AAM_TRACK_NATIVE=0 skips them), then a Cortex-A53 time estimate: instructions /
# (IPC x clock) for IPCs of 0.5 and 1 at 1.2 and 1.5 GHz. qemu counts instructions, it says
# nothing about the board's time per instruction: the estimate is a range, not a measurement.
# OpenMP runs one thread (OMP_NUM_THREADS=1): the counts are the whole work of a frame.
#   scripts/track-instructions.sh [N]      (N tracked frames, default 50; the clip has 74 frames)
# Settings (environment): AAM_TRACK_SYSROOT (kept between runs, default
# /tmp/aam-track-sysroot-arm64), AAM_TRACK_CROSS_BUILD (default /tmp/build-aarch64-track),
# AAM_TRACK_NATIVE_BUILD (a native build with tools/aam and tools/aam-track; default build/,
# configured and built there if missing). First run: about 45 s of downloads (185 packages,
# 430 MB unpacked) and the cross build (5-12 minutes on 2 cores); then about 1 minute.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
frames=${1:-50}
sysroot_dir=${AAM_TRACK_SYSROOT:-/tmp/aam-track-sysroot-arm64}
cross=${AAM_TRACK_CROSS_BUILD:-/tmp/build-aarch64-track}
native=${AAM_TRACK_NATIVE_BUILD:-$root/build}
clip=$root/data/video/franck
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
log() { echo "track-instructions: $*" >&2; }

# The arm64 sysroot: what aam-track and aam link (the annotator in aam needs cpp-httplib and
# its openssl/brotli headers), with every dependency but the toolchain's own C/C++ runtime.
sysroot=$sysroot_dir/root
if [ ! -e "$sysroot/usr/include/opencv4/opencv2/imgcodecs.hpp" ] || [ ! -e "$sysroot/usr/lib/aarch64-linux-gnu/pkgconfig/liblo.pc" ]; then
  log "fetching the arm64 sysroot into $sysroot_dir"
  rm -rf "$sysroot_dir"
  AAM_QEMU_APT_DIR=$sysroot_dir/apt bash "$root/tests/qemu/fetch-debs.sh" --with-depends arm64 "$sysroot_dir" \
    libopencv-core-dev libopencv-imgproc-dev libopencv-imgcodecs-dev liblo-dev zlib1g-dev libstb-dev \
    libeigen3-dev libcli11-dev nlohmann-json3-dev libcpp-httplib-dev libssl-dev libbrotli-dev
fi
launcher=()
command -v ccache > /dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
if [ ! -e "$cross/build.ninja" ]; then
  cmake -S "$root" -B "$cross" -G Ninja -DCMAKE_BUILD_TYPE=Release "${launcher[@]}" \
    -DCMAKE_TOOLCHAIN_FILE="$root/tests/qemu/toolchain-aarch64.cmake" -DAAM_SYSROOT="$sysroot" \
    -DAAM_BUILD_TESTS=OFF > "$work/cmake-cross.log" || { cat "$work/cmake-cross.log" >&2; exit 1; }
fi
log "building aam-track for aarch64 in $cross"
cmake --build "$cross" --target aam-track -j "$(nproc)" > "$work/build-cross.log" || { tail -n 40 "$work/build-cross.log" >&2; exit 1; }
if [ ! -x "$native/tools/aam" ] || [ ! -x "$native/tools/aam-track" ]; then
  [ -e "$native/build.ninja" ] || cmake -S "$root" -B "$native" -G Ninja -DCMAKE_BUILD_TYPE=Release "${launcher[@]}" > "$work/cmake-native.log"
  log "building the native aam and aam-track in $native"
  cmake --build "$native" --target aam aam-track -j "$(nproc)" > "$work/build-native.log" || { tail -n 40 "$work/build-native.log" >&2; exit 1; }
fi

# The model (the float format is little-endian IEEE: one file serves both builds) and the clip.
"$native/tools/aam" train "$clip/train" --color --mesh "$clip/triangles.txt" -o "$work/franck.aam" > "$work/train.log" 2>&1 ||
  { cat "$work/train.log" >&2; exit 1; }
ffmpeg -v error -i "$clip/clip.mp4" -frames:v "$((frames + 1))" -f yuv4mpegpipe -pix_fmt yuv420p "$work/clip.y4m"
head -n 1 "$work/clip.y4m" > "$work/header-only.y4m"  # no frame: start-up alone
size=$(head -n 1 "$work/clip.y4m" | sed -E 's/.* W([0-9]+) H([0-9]+) .*/\1x\2/')
gcc -shared -fPIC -O2 -o "$work/insn_count.so" "$root/tests/qemu/insn_count.c"

libpath=$sysroot/usr/lib/aarch64-linux-gnu:$sysroot/lib/aarch64-linux-gnu:$sysroot/usr/lib
# Runs aam-track on N frames (0: the header-only file), sending the avatar stream (into a file) as
# a sender on the board does, so that c and the pose are computed every frame; prints the instruction count and keeps
# its summary line (tracked, lost) in $work/summary-ARCH-N.
qemu_count_once() {  # N
  local input=$work/clip.y4m
  [ "$1" = 0 ] && input=$work/header-only.y4m
  qemu-aarch64 -L /usr/aarch64-linux-gnu -E LD_LIBRARY_PATH="$libpath" -E OMP_NUM_THREADS=1 \
    -plugin "$work/insn_count.so" "$cross/tools/aam-track" "$work/franck.aam" --input "$input" --frames "$(( $1 > 0 ? $1 : 1 ))" \
    --stream-file "$work/stream-aarch64-$1.aams" \
    > "$work/out-aarch64-$1.txt" 2>&1 || { cat "$work/out-aarch64-$1.txt" >&2; return 1; }
  grep '^aam-track: .* frames from' "$work/out-aarch64-$1.txt" > "$work/summary-aarch64-$1"
  sed -n 's/^guest instructions: //p' "$work/out-aarch64-$1.txt"
}
# qemu's counts vary by about 0.05% from run to run (OpenCV's and TBB's threads, timing): the
# median of three runs. callgrind runs the threads one at a time and varies by less than 0.01%.
qemu_count() {  # N
  local runs=()
  for _ in 1 2 3; do runs+=("$(qemu_count_once "$1")"); done
  printf '%s\n' "${runs[@]}" | sort -n | sed -n 2p
}
callgrind_count() {  # N
  local input=$work/clip.y4m
  [ "$1" = 0 ] && input=$work/header-only.y4m
  OMP_NUM_THREADS=1 valgrind --tool=callgrind --callgrind-out-file="$work/callgrind-$1.out" \
    "$native/tools/aam-track" "$work/franck.aam" --input "$input" --frames "$(( $1 > 0 ? $1 : 1 ))" \
    --stream-file "$work/stream-x86_64-$1.aams" \
    > "$work/out-x86_64-$1.txt" 2>&1 || { cat "$work/out-x86_64-$1.txt" >&2; return 1; }
  grep '^aam-track: .* frames from' "$work/out-x86_64-$1.txt" > "$work/summary-x86_64-$1"
  sed -n 's/^==[0-9]*== Collected : //p' "$work/out-x86_64-$1.txt"
}

report() {  # ARCH COUNT0 COUNT1 COUNTN
  local read
  read=$(sed -E 's/^aam-track: ([0-9]+) frames.*/\1/' "$work/summary-$1-$((frames + 1))")
  if [ "$read" != "$((frames + 1))" ]; then
    echo "track-instructions.sh: $clip/clip.mp4 has $read frames, fewer than 1+$frames: give N of at most $((read - 1))" >&2
    exit 1
  fi
  local per_frame=$(( ($4 - $3) / frames ))
  echo "$1: start-up $2 instructions; first frame (automatic start) $(( $3 - $2 )); a tracked frame $per_frame (mean of $frames, $size)"
  echo "$1: $(sed -E 's/^aam-track: [0-9]+ frames from [^:]*: ([^;]*); (mean residual [0-9.]+).*/\1, \2/' "$work/summary-$1-$((frames + 1))") over the $((frames + 1)) frames"
}
log "counting under qemu-aarch64 (0, 1 and $((frames + 1)) frames)"
a0=$(qemu_count 0); a1=$(qemu_count 1); an=$(qemu_count $((frames + 1)))
report aarch64 "$a0" "$a1" "$an"
if [ "${AAM_TRACK_NATIVE:-1}" != 0 ] && command -v valgrind > /dev/null; then
  log "counting the native build under callgrind"
  x0=$(callgrind_count 0); x1=$(callgrind_count 1); xn=$(callgrind_count $((frames + 1)))
  report x86_64 "$x0" "$x1" "$xn"
fi
# Cortex-A53 estimate: in-order, dual issue; IPC 0.5-1 on this kind of code is an assumption.
awk -v f="$(( (an - a1) / frames ))" -v first="$(( a1 - a0 ))" 'BEGIN {
  printf "Cortex-A53 estimate (assumed IPC 0.5-1, 1.2-1.5 GHz, one core):\n"
  printf "  a tracked frame %.1f-%.1f ms (%.0f-%.0f frames a second); first frame %.0f-%.0f ms\n",
    f / (1.0 * 1.5e9) * 1e3, f / (0.5 * 1.2e9) * 1e3, 1.0 * 1.5e9 / f, 0.5 * 1.2e9 / f,
    first / (1.0 * 1.5e9) * 1e3, first / (0.5 * 1.2e9) * 1e3
  printf "  (IPC 0.5 at 1.2 GHz: %.1f ms, IPC 1 at 1.2 GHz: %.1f ms, IPC 0.5 at 1.5 GHz: %.1f ms, IPC 1 at 1.5 GHz: %.1f ms)\n",
    f / 0.6e9 * 1e3, f / 1.2e9 * 1e3, f / 0.75e9 * 1e3, f / 1.5e9 * 1e3
}'
