#!/usr/bin/env bash
# The device build: the runtime, its tests and aam-play cross-compiled for aarch64 and armhf
# (Debian's cross compilers, firmware-config/toolchains/), the tests run under qemu-user through
# ctest's CMAKE_CROSSCOMPILING_EMULATOR. Desktop parts are off, so nothing needs Eigen or OpenCV.
# The aarch64 build is the board build with DRM/KMS output, as firmware-config/README.md
# documents it: Debian's arm64 libdrm-dev and libdrm2 are downloaded once (a private apt state,
# tests/qemu/fetch-debs.sh; cached in AAM_QEMU_CACHE, a few seconds) and given as AAM_SYSROOT.
# armhf stays framebuffer-only, which is the other documented way.
set -euo pipefail
root=$1
cache=${AAM_QEMU_CACHE:-${TMPDIR:-/tmp}/aam-qemu-cache}/cross-arm64-libdrm
if [ ! -e "$cache/root/usr/lib/aarch64-linux-gnu/pkgconfig/libdrm.pc" ]; then
  rm -rf "$cache"
  AAM_QEMU_APT_DIR="$cache.apt" bash "$root/tests/qemu/fetch-debs.sh" arm64 "$cache" libdrm-dev libdrm2
  rm -rf "$cache.apt"
fi
for arch in aarch64 armhf; do
  build="$root/build-$arch"
  echo "-- cross build for $arch"
  mkdir -p "$build"
  sysroot=()
  [ "$arch" = aarch64 ] && sysroot=(-DAAM_SYSROOT="$cache/root")
  cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release \
    -DCMAKE_TOOLCHAIN_FILE="$root/firmware-config/toolchains/$arch.cmake" "${sysroot[@]}" \
    -DAAM_BUILD_DESKTOP=OFF -DAAM_BUILD_CAPTURE=OFF > "$build/configure.log" || { cat "$build/configure.log"; exit 1; }
  cmake --build "$build" -j "$(nproc)" --target runtime_tests runtime_allocation_tests runtime_stream_tests aam-play aam-panel-fw
  file "$build/tools/aam-play" 2>/dev/null || true
  emulator=(qemu-aarch64 -L /usr/aarch64-linux-gnu -E LD_LIBRARY_PATH="$cache/root/usr/lib/aarch64-linux-gnu")
  [ "$arch" = armhf ] && emulator=(qemu-arm -L /usr/arm-linux-gnueabihf)
  if [ "$arch" = aarch64 ]; then
    # DRM is in: configured with libdrm, linked against it, and its code runs (a file is not a
    # DRM device, which only the DRM path says).
    grep -q "aam_player: DRM/KMS output with libdrm" "$build/configure.log" ||
      { echo "20-runtime-cross: the aarch64 board build did not find libdrm in $cache/root" >&2; cat "$build/configure.log"; exit 1; }
    [[ $(aarch64-linux-gnu-readelf -d "$build/tools/aam-play") == *"Shared library: [libdrm.so.2]"* ]] ||
      { echo "20-runtime-cross: aarch64 aam-play is not linked against libdrm" >&2; exit 1; }
    notdrm=$(mktemp)
    if "${emulator[@]}" "$build/tools/aam-play" --test-pattern --frames 1 --display "drm:$notdrm" 2> "$notdrm.err" ||
       ! grep -q "is not a DRM device" "$notdrm.err"; then
      echo "20-runtime-cross: aarch64 aam-play's DRM output did not run:" >&2; cat "$notdrm.err" >&2; exit 1
    fi
    rm -f "$notdrm" "$notdrm.err"
    echo "-- aarch64: aam-play built with libdrm (DRM/KMS output)"
  fi
  ctest --test-dir "$build" --output-on-failure -j "$(nproc)" -L runtime
  # The board's player renders the same frames as the native one (fixed point: expect identical),
  # in every frame format (the NEON span kernel packs RGB565 itself) and two sizes, over a
  # sweep of c (the mean, single modes both ways, mixtures beyond the clamp).
  frames=$(mktemp -d)
  params="$frames/c.txt"
  printf '0\n20 -10 5\n-30 15\n0 0 40 -25 10\n-60 30 -20 50 -40 20 10\n5 5 5 5 5 5 5 5 5 5 5\n' >"$params"
  for model in cootes-grey cootes-colour cootes-colour-dense; do
    for format in rgb888 rgb565 rgb565be xrgb8888 gray8; do
      for size in 240x240 97x61; do
        args=(--model "$root/tests/runtime/fixtures/$model.aamq" --params-file "$params" --raw --format "$format"
              --size "$size" -q)
        "$root/build/tools/aam-play" "${args[@]}" -o "$frames/native.raw"
        "${emulator[@]}" "$build/tools/aam-play" "${args[@]}" -o "$frames/$arch.raw"
        if ! cmp -s "$frames/native.raw" "$frames/$arch.raw"; then
          echo "20-runtime-cross: $arch renders $model $format $size differently from the native build:" >&2
          "$root/build/tests/aam-frame-psnr" "$frames/native.raw" "$frames/$arch.raw" 0 >&2 || true
          exit 1
        fi
      done
    done
    echo "-- $arch: $model identical to the native build in 5 formats x 2 sizes x 6 c"
  done
  # An avatar stream file (the bundled man's photos interpolated, poses from his landmarks: placed,
  # turned and scaled faces, which the c sweep above does not move): the same frames too. Without
  # -ffp-contract=off (runtime/CMakeLists.txt) aarch64 fused the placement's multiply-adds and 4
  # pixels of 253 frames differed.
  "$root/build/tools/aam-stream-send" --model "$root/tests/runtime/fixtures/cootes-colour-dense.aamq" \
    "$root/tests/player/data/cootes-photos.params" --interpolate 12 -o "$frames/talk.aams" 2>/dev/null
  args=(--model "$root/tests/runtime/fixtures/cootes-colour-dense.aamq" --stream-file "$frames/talk.aams" --raw
        --format rgb565 --size 240x240 --stream-pose map -q)
  "$root/build/tools/aam-play" "${args[@]}" -o "$frames/native.raw"
  "${emulator[@]}" "$build/tools/aam-play" "${args[@]}" -o "$frames/$arch.raw"
  if ! cmp -s "$frames/native.raw" "$frames/$arch.raw"; then
    echo "20-runtime-cross: $arch renders the avatar stream file differently from the native build:" >&2
    "$root/build/tests/aam-frame-psnr" "$frames/native.raw" "$frames/$arch.raw" 0 >&2 || true
    exit 1
  fi
  echo "-- $arch: an avatar stream file (253 posed frames) identical to the native build"
  rm -rf "$frames"
done
