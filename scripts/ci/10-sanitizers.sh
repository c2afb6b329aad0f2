#!/usr/bin/env bash
# The whole test suite again under AddressSanitizer and UndefinedBehaviorSanitizer.
set -euo pipefail
root=$1
# -g1 (line tables) keeps reports readable at a fraction of full debug info's compile time.
# A unity build (each library's or program's files compiled as one; the runtime and the tests
# stay file by file, their files reuse local names) parses and compiles OpenCV's, Eigen's, CLI11's
# and JSON's headers once per target instead of once per file: 970 CPU-seconds for this whole
# build on the 2-core machine. The Release build stays file by file, so that a file missing an
# include still fails there.
BUILD_DIR="$root/build-asan" bash "$root/scripts/build.sh" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DAAM_SANITIZE=ON -DCMAKE_UNITY_BUILD=ON \
  "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O2 -g1 -DNDEBUG" "-DCMAKE_C_FLAGS_RELWITHDEBINFO=-O2 -g1 -DNDEBUG"
# The annotator's goal run (17 trainings and proposals, a measurement) is left to the Release
# suite: its code paths (training, fitting, the regressor, the server) run here in the
# proposal and server tests.
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  ctest --test-dir "$root/build-asan" --output-on-failure -j "$(nproc)" -LE no-sanitizer -E "^annotate goal:"
