#!/usr/bin/env bash
# aam shape3d as a user runs it: the franck clip tracked by its man's model (aam-track
# --landmarks-out), the tracked points made into a 3D shape with the head's angles, a plot and a
# report; the held-out marked frames reached by its projections, mirrored ones turning the other
# way; the depth prior putting the depth of the face the 20 training photos' marks give in a real
# face's range, off leaving the views' own; broken landmark files refused naming the file and the
# line. Then aam train --3d with the
# training photos' marks and the tracked clip as views: the 3D shape kept in the model, shown by
# aam inspect, drawn by --sheets (front, side, above; a turntable as PNG and Y4M), the model still
# exported with its depths (HEAD_3D), which README's lines turn on the board, mirror-like at
# -25 and +25 degrees, and which --no-3d leaves out; --3d-from files that cannot be views
# refused naming them, no model written.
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
# The depth prior (docs/pose3d.md): franck's 20 marked photos, as views, turn too little to pin
# the face's depth (alone they give 0.83 of its width, deeper than a real face); the prior puts
# it within a real face's range (a mean face 0.57, faces some 15% about it), and --depth-prior off
# leaves it as the views gave it.
for pts in "$data"/video/franck/train/*.pts; do
  printf '0 1 0 %s\n' "$(sed -n '/{/,/}/p' "$pts" | grep -v '[{}]' | tr '\n' ' ')"
done >"$tmp/photos.txt"
"$aam" shape3d "$tmp/photos.txt" >"$tmp/photos-out.txt" 2>/dev/null || fail "aam shape3d of the photos' marks failed"
depth=$(sed -n "s/^depth \([0-9.]*\) of the face's width.*/\1/p" "$tmp/photos-out.txt")
alone=$(sed -n 's/^depth prior 1: the views alone gave \([0-9.]*\) .*/\1/p' "$tmp/photos-out.txt")
[ -n "$depth" ] && [ -n "$alone" ] || fail "no depth or depth prior line: $(cat "$tmp/photos-out.txt")"
echo "franck's photos: depth / width $depth with the prior, $alone the views alone"
awk -v d="$depth" 'BEGIN { exit !(d > 0.45 && d < 0.75) }' || fail "the face's depth is $depth of its width, no face's"
"$aam" shape3d "$tmp/photos.txt" --depth-prior off >"$tmp/photos-off.txt" 2>/dev/null ||
  fail "aam shape3d --depth-prior off failed"
grep -q "^depth prior off" "$tmp/photos-off.txt" || fail "--depth-prior off does not say so"
grep -q "^depth $alone of the face's width" "$tmp/photos-off.txt" || fail "--depth-prior off is not the views alone ($alone)"
head -c 8 "$tmp/angles.png" | od -An -tx1 | grep -q "89 50 4e 47" || fail "angles.png is not a PNG"
python3 - "$tmp/shape3d.json" <<'PY' || fail "the report is not what it says"
import json, sys
r = json.load(open(sys.argv[1]))
assert r["views"] == 74 and len(r["frames"]) == 74, r["views"]
assert len(r["mean"]) == 68 and all(len(p) == 3 for p in r["mean"])
assert len(r["modes"]) == 3 and len(r["mirror"]) == 68
p = r["depth_prior"]
assert p["strength"] == 1 and p["distinct_views"] > 0 and p["views_alone_depth_over_width"] > 0, p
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

# aam train --3d --3d-from: 20 photos and the 74 tracked frames.
"$aam" train "$data/video/franck/train" --color --mesh "$data/video/franck/triangles.txt" --3d --3d-from "$tmp/points.txt" \
  --sheets "$tmp/sheets" -o "$tmp/franck3d.aam" >"$tmp/train3d.txt" 2>"$tmp/train3d.err" ||
  { cat "$tmp/train3d.err" >&2; fail "aam train --3d failed"; }
grep -q "3D shape from 94 views" "$tmp/train3d.err" || fail "no progress line for the 3D shape: $(cat "$tmp/train3d.err")"
"$aam" inspect "$tmp/franck3d.aam" >"$tmp/inspect3d.txt"
cat "$tmp/inspect3d.txt"
grep -q "3D shape (section version 1): depth" "$tmp/inspect3d.txt" || fail "aam inspect does not show the 3D shape"
grep -qF "from 94 views: training photos (20, " "$tmp/inspect3d.txt" || fail "aam inspect does not name the photos as views"
grep -qF "$tmp/points.txt (74, " "$tmp/inspect3d.txt" || fail "aam inspect does not name the tracked file as views"
"$aam" inspect "$tmp/franck.aam" | grep -q "no 3D shape" || fail "aam inspect of a 2D model does not say it has no 3D shape"
"$aam" inspect --json "$tmp/franck3d.aam" >"$tmp/inspect3d.json"
python3 - "$tmp/inspect3d.json" <<'PY' || fail "aam inspect --json's 3D shape is not what it says"
import json, sys
s = json.load(open(sys.argv[1]))["shape3d"]
assert s["views"] == 94 and [x["views"] for x in s["sources"]] == [20, 74], s
assert s["points"] == 68 and s["modes"] == 3 and len(s["mode_sd_px"]) == 3, s
assert 0.3 < s["depth_over_width"] < 2.0, s["depth_over_width"]
assert s["reprojection_px"] < 2.0 and s["rigid_reprojection_px"] > s["reprojection_px"], s
assert s["fit_weight"] == 0, s  # aam train leaves the 2D+3D constraint off (docs/fitting.md)
PY
# cap12_edit's 20 photos turn too little to pin his face frame (docs/pose3d.md): training says so.
"$aam" train "$data/video/cap12_edit/train" --3d -o "$tmp/cap12-3d.aam" -q >"$tmp/cap12-3d.txt"
grep -q "its views mirrored turn and roll the other way within [3-9]\.[0-9]* and .*the face frame is loose" \
  "$tmp/cap12-3d.txt" || fail "aam train --3d does not warn of cap12_edit's loose face frame: $(cat "$tmp/cap12-3d.txt")"
grep -q "its views mirrored turn and roll the other way within [0-2]\.[0-9]* and [0-9.]* degrees$" "$tmp/inspect3d.txt" ||
  fail "aam inspect does not show franck's mirror check within 3 degrees"
# aam evaluate measures the 3D shape's projections against held-out marks beside the 2D shapes'.
"$aam" evaluate "$tmp/franck3d.aam" "$data/video/franck/heldout" --fit --init auto --json >"$tmp/eval3d.json"
"$aam" evaluate "$tmp/franck.aam" "$data/video/franck/heldout" --fit --init auto --json >"$tmp/eval2d.json"
python3 - "$tmp/eval3d.json" "$tmp/eval2d.json" <<'PY' || fail "aam evaluate's 3D limit is not what it says"
import json, sys
with3d, flat = (json.load(open(f))["summary"] for f in sys.argv[1:3])
print(f"held-out limits: 2D shapes {with3d['model_limit_px']:.3f} px, 3D projections {with3d['shape3d_limit_px']:.3f} px")
assert 0.5 * with3d["model_limit_px"] < with3d["shape3d_limit_px"] < 3, with3d
assert flat["shape3d_limit_px"] is None, flat
PY
# The 2D+3D constraint (docs/fitting.md): aam fit and aam-track take its weight for a model with a
# 3D shape, the fit reports how far its points end from the 3D shape's projection; a model
# without one is refused, the file named.
heldout=$data/video/franck/heldout/frame_00504.png
"$aam" fit "$tmp/franck3d.aam" "$heldout" --json --shape3d-weight 3 >"$tmp/fit3d.json" || fail "aam fit --shape3d-weight failed"
python3 - "$tmp/fit3d.json" <<'PY' || fail "aam fit --shape3d-weight's JSON is not what it says"
import json, sys
j = json.load(open(sys.argv[1]))
assert j["converged"] and 0 <= j["shape3d_rms_px"] < 3 and j["times_ms"]["shape3d"] > 0, j
# The head's place and size in the photo (the 3D view's), and its non-rigid weights.
x, y = j["head_translation"]
assert 0 < x < 360 and 0 < y < 288 and 0.5 < j["head_scale"] < 3, j
assert len(j["shape3d_weights_sd"]) == 3 and all(abs(w) < 5 for w in j["shape3d_weights_sd"]), j
# The expression apart from the pose: c less its learnt change with the angles, as many values.
assert len(j["expression_c"]) == len(j["c"]) and j["expression_c"] != j["c"], j
PY
# aam expression add on a model that learnt it stores the expression at the reference pose (the
# photo's turn taken out), --as-seen the photo's c; either way the c is saved in the model.
cp "$tmp/franck3d.aam" "$tmp/expr3d.aam"
"$aam" expression add "$tmp/expr3d.aam" open "$heldout" "${heldout%.png}.pts" >"$tmp/expr.txt"
grep -q "at the reference pose: the photo's head turn (yaw .*) taken out" "$tmp/expr.txt" ||
  fail "aam expression add does not take the photo's turn out: $(cat "$tmp/expr.txt")"
"$aam" expression add "$tmp/expr3d.aam" open-seen "$heldout" "${heldout%.png}.pts" --as-seen >"$tmp/expr-seen.txt"
! grep -q "taken out" "$tmp/expr-seen.txt" || fail "aam expression add --as-seen took the turn out"
[ "$("$aam" expression list "$tmp/expr3d.aam" | awk '$1 == "open" || $1 == "open-seen"' | sort -u -k2 | wc -l)" -eq 2 ] ||
  fail "the expression at the reference pose is the same c as seen"
"$track" "$tmp/franck3d.aam" --input "$tmp/clip.y4m" --shape3d-weight 3 --landmarks-out "$tmp/points3d.txt" 2>/dev/null
[ "$(awk '!/^#/ && $2 == 1' "$tmp/points3d.txt" | wc -l)" -eq 74 ] || fail "the constrained tracker lost frames of the clip"
expect_error "$tmp/franck.aam: the model has no 3D shape" "$aam" fit "$tmp/franck.aam" "$heldout" --shape3d-weight 3
expect_error "$tmp/franck.aam: the model has no 3D shape" "$track" "$tmp/franck.aam" --input "$tmp/clip.y4m" --shape3d-weight 3
for png in shape3d turntable; do
  head -c 8 "$tmp/sheets/$png.png" | od -An -tx1 | grep -q "89 50 4e 47" || fail "$png.png is not a PNG"
done
python3 - "$tmp/sheets/turntable.y4m" <<'PY' || fail "turntable.y4m is not a 48-frame 200x200 Y4M"
import sys
data = open(sys.argv[1], "rb").read()
header, _, rest = data.partition(b"\n")
assert header.startswith(b"YUV4MPEG2 W200 H200 F24:1"), header
frame = 6 + 200 * 200 * 3 // 2
assert len(rest) == 48 * frame and all(rest[k * frame:k * frame + 6] == b"FRAME\n" for k in range(48))
PY
"$aam" export "$tmp/franck3d.aam" -o "$tmp/franck3d.aamq" >"$tmp/export.txt" || fail "a model with a 3D shape does not export"
grep -q "head pose: HEAD_3D" "$tmp/export.txt" || fail "the export does not say it carries the head: $(cat "$tmp/export.txt")"
"$aam" inspect "$tmp/franck3d.aamq" | grep -q "head pose: HEAD_3D" || fail "aam inspect does not show HEAD_3D"

# The board turns the head: README's lines, as written there (the model trained there is grey,
# from the 20 photos' marks). Frames at yaw -25 and +25 are mirror images of each other more than
# they are alike; straight on is neither; a 2D export refuses a 'head' line naming it.
play=$(dirname "$aam")/aam-play
(cd "$tmp" && ln -s "$data" data && mkdir -p build/tools && ln -s "$aam" build/tools/aam && ln -s "$play" build/tools/aam-play &&
  build/tools/aam train data/video/franck/train -o franck3d.aam --3d >/dev/null 2>&1 &&
  build/tools/aam export franck3d.aam -o franck3d.aamq >/dev/null &&
  printf 'head -25\nhead 0\nhead 25\nhead 0 15\nhead 0 0 20\n' | build/tools/aam-play --model franck3d.aamq --params-file - -o turned/) ||
  fail "README's turned-head lines fail"
[ "$(ls "$tmp/turned" | wc -l)" = 5 ] || fail "README's turned-head lines do not write 5 frames"
printf 'head -25\nhead 25\n' | "$play" --model "$tmp/franck3d.aamq" --params-file - --image ppm -o "$tmp/ppm/" -q
python3 - "$tmp/ppm/000001.ppm" "$tmp/ppm/000002.ppm" <<'PY' || fail "yaw -25 and +25 are not each other's mirror"
import sys
def grey(path):
    data = open(path, "rb").read()
    fields = data.split(maxsplit=4)
    w, h = int(fields[1]), int(fields[2])
    pix = fields[4]
    return w, h, [[pix[3 * (y * w + x)] for x in range(w)] for y in range(h)]
w, h, left = grey(sys.argv[1])
_, _, right = grey(sys.argv[2])
def diff(a, b):
    return sum(abs(p - q) for ra, rb in zip(a, b) for p, q in zip(ra, rb)) / (w * h)
mirrored = [row[::-1] for row in right]
alike, mirror = diff(left, right), diff(left, mirrored)
print(f"yaw -25 against +25: {alike:.1f} grey levels apart, against +25 mirrored {mirror:.1f}")
assert mirror < 0.85 * alike, "turned the same way, or not turned"
PY
"$aam" export "$tmp/franck3d.aam" -o "$tmp/flat.aamq" --no-3d --no-report | grep -q "head pose: left out" || fail "--no-3d does not say so"
"$aam" inspect "$tmp/flat.aamq" | grep -q "head pose: none" || fail "a --no-3d export still shows a head"
printf '0\nhead 20\n' >"$tmp/turn.txt"
if "$play" --model "$tmp/flat.aamq" --params-file "$tmp/turn.txt" -o "$tmp/flat.y4m" 2>"$tmp/flat.err"; then
  fail "a model without HEAD_3D took a head pose"
fi
grep -q "turn.txt:2: 'head' needs a model with a 3D shape" "$tmp/flat.err" || fail "the refusal does not name the line: $(cat "$tmp/flat.err")"
[ ! -e "$tmp/flat.y4m" ] || fail "a refused run left a file"

# aam fit --json gives the head's angles from the 3D shape: a held-out frame turned to the
# image's right (yaw > 0) and its mirror image turned the other way by as much; the roll too.
# A lost fit still reports (exit 3), so the exit code is not the check here.
ffmpeg -nostdin -loglevel error -i "$data/video/franck/heldout/frame_00504.png" -vf hflip "$tmp/mirrored.png"
"$aam" fit "$tmp/franck3d.aam" "$data/video/franck/heldout/frame_00504.png" --json >"$tmp/fit.json" || true
"$aam" fit "$tmp/franck3d.aam" "$tmp/mirrored.png" --json >"$tmp/fit-mirrored.json" || true
"$aam" fit "$tmp/franck.aam" "$data/video/franck/heldout/frame_00504.png" --json >"$tmp/fit2d.json" || true
python3 - "$tmp/fit.json" "$tmp/fit-mirrored.json" "$tmp/fit2d.json" <<'PY' || fail "aam fit's head angles are not what they should be"
import json, sys
a, b, flat = (json.load(open(p)) for p in sys.argv[1:])
print(f"aam fit: yaw {a['yaw']:.1f}, pitch {a['pitch']:.1f}, roll {a['roll']:.1f}; "
      f"mirrored: yaw {b['yaw']:.1f}, pitch {b['pitch']:.1f}, roll {b['roll']:.1f}")
assert a["yaw"] > 5 and b["yaw"] < -5, "the frame turned right, its mirror left"
assert abs(a["yaw"] + b["yaw"]) < 3 and abs(a["roll"] + b["roll"]) < 3, "the mirror turns and rolls by as much"
assert "yaw" not in flat, "a model without a 3D shape reports no angles"
PY

# --3d-from files that cannot be views: named, and no model written.
printf '0 1 0.2 1 2 3 4 5 6 7 8\n' >"$tmp/four-points.txt"
for bad in bad-number:"bad-number.txt:3:" four-points:"four-points.txt: has 4 points a frame, the model 68"; do
  file=${bad%%:*}
  if "$aam" train "$data/video/franck/train" --3d --3d-from "$tmp/$file.txt" -o "$tmp/$file.aam" -q >/dev/null 2>"$tmp/$file.err"; then
    fail "--3d-from $file.txt was taken"
  fi
  grep -qF "${bad#*:}" "$tmp/$file.err" || fail "the message does not say '${bad#*:}': $(cat "$tmp/$file.err")"
  [ ! -e "$tmp/$file.aam" ] || fail "a model was written with --3d-from $file.txt"
done
if "$aam" train "$data/video/franck/train" --3d-from "$tmp/points.txt" -o "$tmp/no3d.aam" -q >/dev/null 2>"$tmp/no3d.err"; then
  fail "--3d-from without --3d was taken"
fi
grep -q -- "--3d" "$tmp/no3d.err" || fail "the message does not name --3d: $(cat "$tmp/no3d.err")"
echo "ok"
