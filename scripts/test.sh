#!/usr/bin/env bash
# Sets up a fresh Debian 12 machine, builds, and runs every test:
#   1. scripts/setup.sh (apt packages in scripts/deps/*.txt, then scripts/deps/*.sh hooks)
#   2. a Release build in build/ and its ctest suite
#   3. every further stage in scripts/ci/*.sh in name order (sanitizers, cross builds, fuzzing,
#      emulated hardware); each gets the repository root as $1 and fails the run on failure.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$root"
bash scripts/setup.sh
start=$(date +%s)
echo "== build (Release)"
BUILD_DIR="$root/build" bash scripts/build.sh -DCMAKE_BUILD_TYPE=Release
echo "== tests (Release)"
ctest --test-dir "$root/build" --output-on-failure -j "$(nproc)"
for stage in scripts/ci/*.sh; do
  [ -e "$stage" ] || continue
  echo "== stage $(basename "$stage") ($(( $(date +%s) - start )) s so far)"
  bash "$stage" "$root"
done
echo "== all tests passed in $(( $(date +%s) - start )) s"
