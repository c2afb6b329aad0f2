#!/usr/bin/env bash
# The device build: the runtime, its tests and aam-play cross-compiled for aarch64 and armhf
# (Debian's cross compilers, firmware-config/toolchains/), the tests run under qemu-user through
# ctest's CMAKE_CROSSCOMPILING_EMULATOR. Desktop parts are off, so nothing needs Eigen or OpenCV.
set -euo pipefail
root=$1
for arch in aarch64 armhf; do
  build="$root/build-$arch"
  echo "-- cross build for $arch"
  mkdir -p "$build"
  cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release \
    -DCMAKE_TOOLCHAIN_FILE="$root/firmware-config/toolchains/$arch.cmake" \
    -DAAM_BUILD_DESKTOP=OFF -DAAM_BUILD_CAPTURE=OFF > "$build/configure.log" || { cat "$build/configure.log"; exit 1; }
  cmake --build "$build" -j "$(nproc)" --target runtime_tests runtime_allocation_tests aam-play
  file "$build/tools/aam-play" 2>/dev/null || true
  ctest --test-dir "$build" --output-on-failure -j "$(nproc)" -L runtime
done
