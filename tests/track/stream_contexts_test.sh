#!/usr/bin/env bash
# aam-stream-contexts measures where version 5's adaptive bits start (the table in
# runtime/src/avatar_stream_start.inc) from version 4 calls: on the committed franck clip's call
# by its 20-frame 2D model it prints the table's 393 entries, every one within [128, 1920] of
# 2048, the bits the call codes measured (c's and the light's) and those it never codes (the
# head's angles: a 2D model sends none) left at one half; --clamp narrows the range; a version 5
# file (whose bits start where this program's table says, not at one half) is refused, as are a
# model without its call and a --clamp out of range.
# Usage: stream_contexts_test.sh AAM AAM_TRACK AAM_STREAM_CONTEXTS DATA_DIR
set -euo pipefail
aam=$1
track=$2
contexts=$3
data=$4
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
# shellcheck source=tests/cli_helpers.sh
source "$(dirname "${BASH_SOURCE[0]}")/../cli_helpers.sh"
export OMP_NUM_THREADS=1
franck=$data/video/franck
"$aam" train "$franck/train" --color --mesh "$franck/triangles.txt" -o "$tmp/f.aam" -q >/dev/null 2>&1
"$aam" export "$tmp/f.aam" -o "$tmp/f.aamq" >/dev/null
ffmpeg -nostdin -loglevel error -i "$franck/clip.mp4" -f yuv4mpegpipe -pix_fmt yuv420p "$tmp/clip.y4m"
"$track" "$tmp/f.aam" --input "$tmp/clip.y4m" --stream-file "$tmp/v4.aams" --stream-version 4 2>/dev/null
"$track" "$tmp/f.aam" --input "$tmp/clip.y4m" --stream-file "$tmp/v5.aams" 2>/dev/null

"$contexts" "$tmp/f.aamq" "$tmp/v4.aams" >"$tmp/table.inc" 2>"$tmp/log" || { cat "$tmp/log" >&2; fail "aam-stream-contexts failed"; }
grep -q "v4.aams: 74 frames" "$tmp/log" || fail "not the clip's 74 frames: $(cat "$tmp/log")"
grep -v '^//' "$tmp/table.inc" | tr -d ' \n' | tr ',' '\n' | grep -v '^$' >"$tmp/entries"
[ "$(wc -l <"$tmp/entries")" -eq 393 ] || fail "$(wc -l <"$tmp/entries") entries, not 393"
awk '$1 < 128 || $1 > 1920 { bad = 1 } END { exit bad }' "$tmp/entries" || fail "an entry outside [128, 1920]"
# Rows of 10 (runtime/src/avatar_stream.cpp, kMeasuredStart): the deltas of c modes 0..11, pose
# (4), light (6), head (3), then the absolute values' rows. Mode 0's zero flag and the light's
# were counted; the head's rows, which this call never codes, stay at one half.
entry() { sed -n "$(( $1 + 1 ))p" "$tmp/entries"; }
[ "$(entry 0)" -ne 1024 ] || fail "c mode 0's zero flag was not measured"
measured_light=0
for row in 16 17 18 19 20 21; do [ "$(entry $(( row * 10 )))" -ne 1024 ] && measured_light=$(( measured_light + 1 )); done
[ "$measured_light" -ge 4 ] || fail "only $measured_light of the light's zero flags were measured"
for row in 22 23 24; do
  for bin in 0 1 2 3 4 5 6 7 8 9; do
    [ "$(entry $(( row * 10 + bin )))" -eq 1024 ] || fail "head row $row bin $bin moved in a call without angles"
  done
done
"$contexts" --clamp 512 "$tmp/f.aamq" "$tmp/v4.aams" 2>/dev/null | grep -v '^//' | tr -d ' \n' | tr ',' '\n' |
  awk 'NF && ($1 < 512 || $1 > 1536) { bad = 1 } END { exit bad }' || fail "--clamp 512 leaves an entry outside [512, 1536]"
expect_error "holds version 5 packets, not 4 (write it with aam-track --stream-version 4)" \
  "$contexts" "$tmp/f.aamq" "$tmp/v5.aams"
expect_error "f.aamq has no call beside it (give MODEL.aamq CALL.aams pairs)" "$contexts" "$tmp/f.aamq"
expect_error "--clamp: Value 2000 not in range 1 to 1024" "$contexts" --clamp 2000 "$tmp/f.aamq" "$tmp/v4.aams"
echo "aam-stream-contexts: 393 entries from the clip's call; $measured_light of 6 light zero flags measured"
