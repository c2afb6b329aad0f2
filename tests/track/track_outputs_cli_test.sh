#!/usr/bin/env bash
# aam-track's outputs when one of them fails part way (a full disk, made here by a file size
# limit): the others are still written whole, the lost one is named and the run fails; and an
# exported .aamq given as the model says what to give instead.
# Usage: track_outputs_cli_test.sh AAM AAM_TRACK DATA_DIR
set -euo pipefail
aam=$1
track=$2
data=$3
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
# shellcheck source=tests/cli_helpers.sh
source "$(dirname "${BASH_SOURCE[0]}")/../cli_helpers.sh"
export OMP_NUM_THREADS=1
clip=$data/video/franck/clip.mp4
"$aam" train "$data/video/franck/train" --color --mesh "$data/video/franck/triangles.txt" -o "$tmp/franck.aam" -q \
  >"$tmp/train.txt"
frames=8
ffmpeg -nostdin -loglevel error -i "$clip" -frames:v "$frames" -f yuv4mpegpipe -pix_fmt yuv420p "$tmp/clip.y4m"

# A limit of 64 KB a file: the overlay (hundreds of KB a frame) passes it at its first frame, the
# parameters and landmarks of 8 frames stay below it.
echo "the overlay of an earlier run" >"$tmp/o.y4m"
if (ulimit -f 64; "$track" "$tmp/franck.aam" --input "$tmp/clip.y4m" --params-out "$tmp/p.txt" \
      --landmarks-out "$tmp/l.txt" --overlay "$tmp/o.y4m") >"$tmp/out" 2>"$tmp/err"; then
  fail "a run whose overlay could not be written succeeded"
fi
grep -qF "o.y4m: write error: File too large (that output is lost; the others were written)" "$tmp/err" ||
  { cat "$tmp/err" >&2; fail "the lost overlay is not named"; }
{ [ -f "$tmp/p.txt" ] && [ "$(wc -l <"$tmp/p.txt")" -eq "$frames" ]; } ||
  { cat "$tmp/err" >&2; fail "--params-out was not written whole beside the failed overlay"; }
{ [ -f "$tmp/l.txt" ] && [ "$(grep -vc '^#' "$tmp/l.txt")" -eq "$frames" ]; } ||
  fail "--landmarks-out was not written whole beside the failed overlay"
grep -q "^aam-track: $frames frames from" "$tmp/err" || fail "the run did not go on to the end: $(cat "$tmp/err")"
[ "$(cat "$tmp/o.y4m")" = "the overlay of an earlier run" ] || fail "the failed overlay changed the earlier file"
leftover=$(find "$tmp" -name '*.tmp-*' -print -quit)
[ -z "$leftover" ] || fail "a temporary file was left behind: $leftover"

# The exported model where the trainer's is wanted.
"$aam" export "$tmp/franck.aam" -o "$tmp/franck.aamq" >"$tmp/out"
expect_error "franck.aamq: this is an exported device model (.aamq); give the trainer's .aam" \
  "$track" "$tmp/franck.aamq" --input "$tmp/clip.y4m"
echo "aam-track outputs: all checks passed"
