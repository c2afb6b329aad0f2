#!/usr/bin/env bash
# The whole test suite again under AddressSanitizer and UndefinedBehaviorSanitizer.
set -euo pipefail
root=$1
# -g1 (line tables) keeps reports readable at a fraction of full debug info's compile time.
# A unity build (the project's default, CMakeLists.txt; the runtime and the tests stay file by
# file) parses and compiles OpenCV's, Eigen's, CLI11's and JSON's headers once per batch instead
# of once per file.
# -O1, as AddressSanitizer's documentation suggests, not -O2: the optimiser is much of what these
# files cost (model/builder's unity file 76 -> 61 CPU-seconds, model/fit's 65 -> 44; the whole
# build 762 CPU-seconds against 970 at -O2), while the tests' CPU time grew by about 8%
# (fitting, conformance, model tests, aam build on a clip, run A/B with the -O2 binaries).
BUILD_DIR="$root/build-asan" bash "$root/scripts/build.sh" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DAAM_SANITIZE=ON -DCMAKE_UNITY_BUILD=ON \
  "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g1 -DNDEBUG" "-DCMAKE_C_FLAGS_RELWITHDEBINFO=-O1 -g1 -DNDEBUG"
# The annotator's goal run (17 trainings and proposals, a measurement) is left to the Release
# suite: its code paths (training, fitting, the regressor, the server) run here in the
# proposal and server tests.
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  ctest --test-dir "$root/build-asan" --output-on-failure -j "$(nproc)" -LE no-sanitizer -E "^annotate goal:"
