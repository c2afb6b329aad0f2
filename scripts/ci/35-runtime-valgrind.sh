#!/usr/bin/env bash
# The player's frame loop allocates nothing: valgrind's heap totals for 10 and 1,000 frames of
# aam-play (Release build from the main CI stage, committed Cootes colour fixture) must be equal.
set -euo pipefail
root=$1
player="${AAM_BUILD_DIR:-$root/build}/tools/aam-play"
model="$root/tests/runtime/fixtures/cootes-colour.aamq"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
# Frame i sweeps mode (i mod modes) through -3..3 sd (scripts/sweep-params.sh).
# Each run gets its own folder, named with four digits, and the same file names: the paths'
# lengths, and so the bytes the player allocates for them, must not differ between the runs.
for frames in 10 1000; do
  run=$work/$(printf %04d "$frames")
  mkdir -p "$run"
  bash "$root/scripts/sweep-params.sh" "$model" "$frames" > "$run/params.txt"
  valgrind --tool=memcheck --error-exitcode=3 "$player" --model "$model" --params-file "$run/params.txt" \
    -o "$run/out.y4m" --size 240x240 --format rgb565 -q 2> "$work/valgrind-$frames.log"
  grep -E "total heap usage" "$work/valgrind-$frames.log" | sed "s/^==[0-9]*==/  $frames frames:/"
done
allocs() { grep -Eo "total heap usage: [0-9,]+ allocs, [0-9,]+ frees, [0-9,]+ bytes" "$work/valgrind-$1.log"; }
if [ "$(allocs 10)" != "$(allocs 1000)" ]; then
  echo "aam-play allocates per frame: 10 frames '$(allocs 10)' vs 1000 frames '$(allocs 1000)'" >&2
  exit 1
fi
echo "-- heap totals equal for 10 and 1000 frames: the frame loop allocates nothing"
