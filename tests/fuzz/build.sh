#!/usr/bin/env bash
# Builds the libFuzzer targets of the CI's fuzz stages (scripts/ci/3*-fuzz.sh and the recording
# fuzzer of 40-capture-qemu.sh) with clang, ASan and UBSan, into one build folder that they share
# (AAM_FUZZ_BUILD, default REPO_ROOT/build-fuzz), and prints that folder.
#   Usage: tests/fuzz/build.sh REPO_ROOT TARGET...
# The folder is a CMake build of the project with -DAAM_FUZZ=ON: the fuzzers are CMake targets
# (tests/fuzz/CMakeLists.txt) that link the project's own libraries, so a file added to a library
# is fuzzed without a list here to update. ninja builds only the targets asked for and what they
# link (each file compiled once, on every core); the trainer, the annotator's server and the
# programs are configured but not compiled. Every object is instrumented with
# -fsanitize=fuzzer-no-link (coverage for libFuzzer), ASan and UBSan; the fuzzers link with
# -fsanitize=fuzzer, the seed makers (make_seeds, make_stream_seeds) without libFuzzer but with
# ASan and UBSan, so the seeds are made under the sanitizers too.
set -euo pipefail
root=${1:?usage: tests/fuzz/build.sh REPO_ROOT TARGET...}
shift
out=${AAM_FUZZ_BUILD:-$root/build-fuzz}

# -O1 -g without NDEBUG (the project's asserts stay on), as the fuzzers were always built. The
# tests are configured (not built) because make_seeds links the runtime tests' library. File by
# file, not the project's default unity build: the only build where each of these libraries'
# files must compile with its own includes.
args=(-S "$root" -B "$out" -G Ninja -Wno-dev
  -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++
  -DCMAKE_BUILD_TYPE=Fuzz "-DCMAKE_CXX_FLAGS_FUZZ=-O1 -g" "-DCMAKE_C_FLAGS_FUZZ=-O1 -g"
  -DAAM_FUZZ=ON -DAAM_BUILD_DESKTOP=ON -DAAM_BUILD_CAPTURE=ON -DAAM_BUILD_TESTS=ON
  -DCMAKE_UNITY_BUILD=OFF)
# Configured once per folder (the first stage's run; the later stages only build), and again
# when these arguments change: ninja itself re-runs CMake when a CMakeLists.txt or a globbed
# folder changes.
stamp="$out/aam-fuzz-configure.args"
if [ ! -f "$out/CMakeCache.txt" ] || [ "$(cat "$stamp" 2>/dev/null)" != "${args[*]}" ]; then
  cmake "${args[@]}" >&2
  echo "${args[*]}" >"$stamp"
fi
ninja -C "$out" -j "$(nproc)" "$@" >&2
echo "$out"
