#!/usr/bin/env bash
# aam shape3d as a user runs it: the franck clip tracked by its man's model (aam-track
# --landmarks-out), the tracked points made into a 3D shape with the head's angles, a plot and a
# report; the held-out marked frames reached by its projections, mirrored ones turning the other
# way; broken landmark files refused naming the file and the line.
# Usage: shape3d_cli_test.sh AAM AAM_TRACK DATA_DIR
set -euo pipefail
aam=$1
track=$2
data=$3
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
# shellcheck source=tests/cli_helpers.sh
source "$(dirname "${BASH_SOURCE[0]}")/../cli_helpers.sh"
export OMP_NUM_THREADS=1
"$aam" train "$data/video/franck/train" --color --mesh "$data/video/franck/triangles.txt" -o "$tmp/franck.aam" -q >/dev/null
ffmpeg -nostdin -loglevel error -i "$data/video/franck/clip.mp4" -f yuv4mpegpipe -pix_fmt yuv420p "$tmp/clip.y4m"
"$track" "$tmp/franck.aam" --input "$tmp/clip.y4m" --landmarks-out "$tmp/points.txt" 2>/dev/null
"$aam" shape3d "$tmp/points.txt" --model "$tmp/franck.aam" --heldout "$data/video/franck/heldout" \
  --plot "$tmp/angles.png" --report "$tmp/shape3d.json" >"$tmp/out.txt" 2>"$tmp/err.txt" ||
  { cat "$tmp/err.txt" >&2; fail "aam shape3d failed"; }
cat "$tmp/out.txt"
grep -q "recovering a 3D shape from 74 views" "$tmp/err.txt" || fail "no progress line"
rms=$(sed -n 's/.*modes: reprojection \([0-9.]*\) px.*/\1/p' "$tmp/out.txt")
awk -v r="$rms" 'BEGIN { exit !(r < 1.0) }' || fail "the 3D shape does not reproject the tracked points: $rms px"
held=$(sed -n 's/.*nearest projection is \([0-9.]*\) px.*/\1/p' "$tmp/out.txt")
awk -v r="$held" 'BEGIN { exit !(r < 4.0) }' || fail "the 3D shape's projections are $held px from the held-out marks"
head -c 8 "$tmp/angles.png" | od -An -tx1 | grep -q "89 50 4e 47" || fail "angles.png is not a PNG"
python3 - "$tmp/shape3d.json" <<'PY' || fail "the report is not what it says"
import json, sys
r = json.load(open(sys.argv[1]))
assert r["views"] == 74 and len(r["frames"]) == 74, r["views"]
assert len(r["mean"]) == 68 and all(len(p) == 3 for p in r["mean"])
assert len(r["modes"]) == 3 and len(r["mirror"]) == 68
PY

# Broken landmark files: the file and the line named, a non-zero exit, no report written.
printf '# frame tracked residual x y\n0 1 0.2 1 2 3 4 5 6 7 8\n1 1 0.2 1 2 x 4 5 6 7 8\n' >"$tmp/bad-number.txt"
printf '0 1 0.2 1 2 3 4 5 6 7 8\n1 1 0.2 1 2 3 4 5 6 7 8 9 10\n' >"$tmp/bad-count.txt"
printf '# nothing\n' >"$tmp/empty.txt"
for bad in bad-number:2 bad-count:2 empty:0; do
  file=${bad%%:*}
  if "$aam" shape3d "$tmp/$file.txt" --report "$tmp/$file.json" >/dev/null 2>"$tmp/$file.err"; then
    fail "$file.txt was taken"
  fi
  grep -q "$file.txt" "$tmp/$file.err" || fail "the message does not name $file.txt: $(cat "$tmp/$file.err")"
  [ ! -e "$tmp/$file.json" ] || fail "a report was written for $file.txt"
done
grep -q "bad-number.txt:3:" "$tmp/bad-number.err" || fail "the line is not named: $(cat "$tmp/bad-number.err")"
echo "ok"
