#!/usr/bin/env bash
# aam build as a user runs it, with no marks: the committed clips piped from ffmpeg give models
# that track their clip; the frame choice takes the eyes-closed frames of the franck clip (seen
# by eye: frames 14-25 and 54-57, laughing) when it may keep only a few; the refinement does not
# move marks away from the checked marks of the cap12_edit frames; bad input is refused clearly
# and leaves nothing behind.
# Under the sanitizers (AAM_TEST_UNDER_SANITIZERS=1, which tests/builder.cmake sets when
# AAM_SANITIZE is on) every step runs, on less: dlib's detector on each frame is most of the time
# and runs about 5 times slower there (the whole test 125 s against 24 s in Release). The clip
# step builds cap12_edit only, the 12-frame choice reads franck's first 30 frames (its blink,
# frames 14-25, among them), the refinement trains on 20 of 24 photos and judges by the other 4
# (the raw build's --rounds 0 is every other build's default), the build with nothing to judge by
# has 12 photos, and the bad clips are shorter. The Release suite runs it all.
# Usage: build_cli_test.sh AAM AAM_TRACK DATA_DIR
set -euo pipefail
aam=$1
track=$2
data=$3
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
# shellcheck source=tests/cli_helpers.sh
source "$(dirname "${BASH_SOURCE[0]}")/../cli_helpers.sh"
export OMP_NUM_THREADS=1
light=${AAM_TEST_UNDER_SANITIZERS:-0}
clips=(cap12_edit franck)
[ "$light" = 1 ] && clips=(cap12_edit)


no_leftovers() {
  local left
  left=$(find "$1" -name '.*.tmp-*')
  [ -z "$left" ] || fail "a temporary left in $1: $left"
}

# 1. Each clip through a pipe, as a user writes it; the model tracks the clip it came from.
for name in "${clips[@]}"; do
  clip=$data/video/$name/clip.mp4
  ffmpeg -nostdin -loglevel error -i "$clip" -f yuv4mpegpipe -pix_fmt yuv420p "$tmp/$name.y4m"
  frames=$(ffprobe -v error -count_frames -select_streams v:0 -show_entries stream=nb_read_frames -of csv=p=0 "$clip")
  mkdir "$tmp/$name-out"
  ffmpeg -nostdin -loglevel error -i "$clip" -f yuv4mpegpipe -pix_fmt yuv420p - |
    "$aam" build - -o "$tmp/$name-out/me.aam" --report "$tmp/$name-out/report.json" --marks-out "$tmp/$name-out/marks" \
      --sheets "$tmp/$name-out/sheets" >"$tmp/$name-build.txt" 2>"$tmp/$name-build.err" ||
    { cat "$tmp/$name-build.err" >&2; fail "aam build failed on the $name clip"; }
  grep -q "^$frames frames read" "$tmp/$name-build.txt" || fail "$name: not every frame read: $(head -1 "$tmp/$name-build.txt")"
  grep -q "finding the face" "$tmp/$name-build.err" || fail "$name: no progress shown"
  chosen=$(python3 -c "import json,sys; print(len(json.load(open(sys.argv[1]))['chosen']))" "$tmp/$name-out/report.json")
  [ "$chosen" -ge 40 ] || fail "$name: only $chosen frames chosen of $frames"
  [ "$(find "$tmp/$name-out/marks" -name '*.png' | wc -l)" -eq "$chosen" ] || fail "$name: --marks-out has not one PNG a chosen frame"
  [ "$(find "$tmp/$name-out/marks" -name '*.pts' | wc -l)" -eq "$chosen" ] || fail "$name: --marks-out has not one .pts a chosen frame"
  [ -s "$tmp/$name-out/sheets/mean.png" ] || fail "$name: no mean face in --sheets"
  no_leftovers "$tmp/$name-out"
  # The marks written train a model as hand marks do.
  "$aam" train "$tmp/$name-out/marks" -o "$tmp/$name-retrained.aam" -q >/dev/null || fail "$name: the written marks do not train"
  "$track" "$tmp/$name-out/me.aam" --input "$tmp/$name.y4m" 2>"$tmp/$name-track.log" ||
    { cat "$tmp/$name-track.log" >&2; fail "aam-track failed with the built $name model"; }
  summary=$(tail -1 "$tmp/$name-track.log")
  echo "$name: $(grep '^trained on' "$tmp/$name-build.txt"); $summary"
  echo "$summary" | grep -qE "$frames frames from .*: $frames tracked, 0 lost" || fail "the built $name model lost its clip: $summary"
done

# 2. Only 12 of the franck clip's 74 frames may be kept: the eyes-closed frames are among them.
#    With --3d the model keeps a 3D shape whose views are every frame the face was found in (the
#    12 trained frames' marks, the others' landmarks), its depth a face's (docs/pose3d.md).
if [ "$light" = 1 ]; then
  ffmpeg -nostdin -loglevel error -i "$data/video/franck/clip.mp4" -frames:v 30 -f yuv4mpegpipe -pix_fmt yuv420p "$tmp/franck.y4m"
fi
"$aam" build "$tmp/franck.y4m" -o "$tmp/few.aam" --frames 12 --3d --report "$tmp/few.json" -q -v >"$tmp/few.txt"
candidates=$(sed -n 's/^[0-9]* frames read, \([0-9]*\) kept as candidates.*/\1/p' "$tmp/few.txt")
grep -qF "from $candidates views: the trained frames' marks (12, " "$tmp/few.txt" ||
  fail "the 3D shape's views are not the $candidates frames the face was found in: $(grep -A3 '3D shape' "$tmp/few.txt")"
grep -q "^    depth prior 1: the views alone gave" "$tmp/few.txt" || fail "aam build --3d does not say what the depth prior did"
# c's change with the head's angles, learnt over every frame the face was found in (up to 400).
grep -q "^the expression apart from the pose: the head's angles explain [0-9]*% of c's variance over $candidates frames" \
  "$tmp/few.txt" || fail "aam build --3d does not learn the expression apart from the pose: $(grep 'apart' "$tmp/few.txt")"
"$aam" inspect --json "$tmp/few.aam" >"$tmp/few-inspect.json"
python3 - "$tmp/few-inspect.json" "$candidates" <<'PY' || fail "aam build --3d's 3D shape is not what it says"
import json, sys
s = json.load(open(sys.argv[1]))["shape3d"]
print(f"aam build --3d: depth {s['depth_over_width']:.2f} of the width from {s['views']} views")
assert s["views"] == int(sys.argv[2]) and s["points"] == 68, s
assert 0.45 < s["depth_over_width"] < 0.85, s["depth_over_width"]
# A built model's 3D shape (docs/pose3d.md): 7 modes, one for every 10 views when they are fewer.
assert s["fit_weight"] == 20 and s["modes"] == min(7, s["views"] // 10), s
assert len(s["c_per_degree"]) > 0 and all(len(row) == 3 for row in s["c_per_degree"]), s
PY
#    Its fits take that constraint unless told otherwise.
"$track" "$tmp/few.aam" --input "$tmp/franck.y4m" -v 2>"$tmp/few-track.log" >"$tmp/few-track.out"
grep -qF "the 2D+3D constraint at weight 20 (the model's own" "$tmp/few-track.log" ||
  fail "aam-track does not take the built model's 2D+3D constraint: $(head -3 "$tmp/few-track.log")"
"$track" "$tmp/few.aam" --input "$tmp/franck.y4m" -v --shape3d-weight 0 2>"$tmp/few-track.log" >"$tmp/few-track.out"
! grep -q "2D+3D constraint" "$tmp/few-track.log" || fail "--shape3d-weight 0 does not turn the model's constraint off"
[ "$(sed -n 's/^  chosen frames://p' "$tmp/few.txt" | wc -w)" -eq 12 ] || fail "-v does not list the 12 chosen frames"
python3 - "$tmp/few.json" <<'PY' || fail "the frame choice missed the eyes closed: $(cat "$tmp/few.txt")"
import json, sys
r = json.load(open(sys.argv[1]))
frames = sorted(c["frame"] for c in r["chosen"])
closed = [f for f in frames if 14 <= f <= 25 or 54 <= f <= 57]
print("12 frames chosen:", frames, "eyes closed in", closed, "; blink reported:", r["coverage"]["blink"])
sys.exit(0 if closed and r["coverage"]["blink"] and len(frames) == 12 else 1)
PY

# 3. The refinement against the checked marks: the 30 marked cap12_edit frames as a folder of
#    photos (aam build reads no .pts), 20 of them trained on and the rest judging each round,
#    built with no refinement and with it; the final marks must not be farther from the checked
#    ones than dlib's were. With every photo trained on there is nothing to judge by: no rounds.
mkdir "$tmp/photos"
cp "$data"/video/cap12_edit/train/*.png "$data"/video/cap12_edit/heldout/*.png "$tmp/photos/"
if [ "$light" = 1 ]; then
  # 24 of the 30 photos for the refinement, 12 of them for the build with nothing to judge by.
  mkdir "$tmp/photos12"
  find "$tmp/photos" -name '*.png' | sort | sed -n '25,$p' | xargs rm
  find "$tmp/photos" -name '*.png' | sort | head -12 | xargs cp -t "$tmp/photos12"
  "$aam" build "$tmp/photos" -o "$tmp/refined.aam" --frames 20 --rounds 4 --report "$tmp/refined.json" -q >"$tmp/refined.txt"
  "$aam" build "$tmp/photos12" -o "$tmp/all.aam" --rounds 4 -q >"$tmp/all.txt"
  grep -q "refinement: none, every usable frame is trained on" "$tmp/all.txt" || fail "unjudged rounds ran: $(cat "$tmp/all.txt")"
  python3 - "$tmp/refined.json" <<'PY' || fail "the refinement did not run: $(cat "$tmp/refined.txt")"
import json, sys
r = json.load(open(sys.argv[1]))
print(f"refinement under the sanitizers: {len(r['chosen'])} photos, {len(r['rounds'])} rounds")
sys.exit(0 if len(r["chosen"]) >= 18 and len(r["rounds"]) >= 1 else 1)
PY
else
ls "$data"/video/cap12_edit/train/*.pts "$data"/video/cap12_edit/heldout/*.pts | sort -t_ -k3 >"$tmp/truth.txt"
"$aam" build "$tmp/photos" -o "$tmp/raw.aam" --frames 20 --rounds 0 --report "$tmp/raw.json" -q >/dev/null
"$aam" build "$tmp/photos" -o "$tmp/refined.aam" --frames 20 --rounds 4 --report "$tmp/refined.json" -q >"$tmp/refined.txt"
"$aam" build "$tmp/photos" -o "$tmp/all.aam" --rounds 4 -q >"$tmp/all.txt"
grep -q "refinement: none, every usable frame is trained on" "$tmp/all.txt" || fail "unjudged rounds ran: $(cat "$tmp/all.txt")"
python3 - "$tmp/raw.json" "$tmp/refined.json" "$tmp/truth.txt" <<'PY' || fail "the refinement moved the marks away from the checked marks"
import json, math, sys
truth = {}
for i, path in enumerate(sorted(open(sys.argv[3]).read().split(), key=lambda p: p.rsplit("/", 1)[1])):
    lines = open(path).read().split("{")[1].split("}")[0].split()
    truth[i] = [float(v) for v in lines]
def error(report):
    r = json.load(open(report))
    total, n = 0.0, 0
    for c in r["chosen"]:
        dx, dy = c["crop_offset"]
        m, t = c["marks"], truth[c["frame"]]
        total += sum(math.hypot(m[2*k] + dx - t[2*k], m[2*k+1] + dy - t[2*k+1]) for k in range(68)) / 68
        n += 1
    return total / n, n, len(r["rounds"])
raw, n_raw, _ = error(sys.argv[1])
refined, n_refined, rounds = error(sys.argv[2])
print(f"against the checked marks: dlib {raw:.3f} px ({n_raw} photos), refined {refined:.3f} px ({n_refined} photos, {rounds} rounds)")
sys.exit(0 if n_raw == 20 and n_refined >= 18 and rounds >= 1 and refined <= raw + 0.05 else 1)
PY
fi

# 4. Bad input: a clear message, a non-zero exit, nothing written.
mkdir "$tmp/bad"
# Frames of the bad clips: no face, a face in 3 frames only, two faces, a cut inside a frame.
pattern=40 three=75 two=30 cut=3000000
[ "$light" = 1 ] && pattern=12 three=36 two=12 cut=1000000
ffmpeg -nostdin -loglevel error -f lavfi -i testsrc=size=400x300:rate=25 -frames:v "$pattern" -f yuv4mpegpipe -pix_fmt yuv420p "$tmp/pattern.y4m"
expect_error "only 0 of $pattern frames show a usable face" "$aam" build "$tmp/pattern.y4m" -o "$tmp/bad/x.aam" -q
grep -q "no face found: $pattern" "$tmp/err" || fail "the refusal does not say why: $(cat "$tmp/err")"
# A face in 3 frames only: the others painted over.
ffmpeg -nostdin -loglevel error -i "$tmp/cap12_edit.y4m" -frames:v "$three" \
  -vf "drawbox=enable='not(between(n,30,32))':x=0:y=0:w=iw:h=ih:color=gray:t=fill" -f yuv4mpegpipe -pix_fmt yuv420p "$tmp/three.y4m"
expect_error "only 3 of $three frames show a usable face, at least 10 are needed" "$aam" build "$tmp/three.y4m" -o "$tmp/bad/x.aam" -q
# Two people side by side.
ffmpeg -nostdin -loglevel error -i "$data/video/cap12_edit/clip.mp4" -i "$data/video/franck/clip.mp4" \
  -filter_complex "[1:v]scale=-2:300[b];[0:v][b]hstack" -frames:v "$two" -f yuv4mpegpipe -pix_fmt yuv420p "$tmp/two.y4m"
expect_error "two faces as large as each other" "$aam" build "$tmp/two.y4m" -o "$tmp/bad/x.aam" -q
# A Y4M cut inside a frame, and a recording cut inside a frame.
head -c "$cut" "$tmp/cap12_edit.y4m" >"$tmp/cut.y4m"
expect_error "cut.y4m" "$aam" build "$tmp/cut.y4m" -o "$tmp/bad/x.aam" -q
rec=$(dirname "${BASH_SOURCE[0]}")/../capture/fixtures/franck_yuyv.aamrec
head -c $(( $(stat -c %s "$rec") - 5000 )) "$rec" >"$tmp/cut.aamrec"  # inside its last frame
expect_error "cut.aamrec: frame 3 at offset" "$aam" build "$tmp/cut.aamrec" -o "$tmp/bad/rec.aam" -q
grep -q "truncated payload" "$tmp/err" || fail "the cut recording's refusal does not say why: $(cat "$tmp/err")"
expect_error "no photos in the folder" "$aam" build "$tmp/bad" -o "$tmp/bad/x.aam" -q
# A --marks-out folder that cannot be made: refused first, naming it, before any frame is read.
printf 'not a folder' >"$tmp/bad-parent"
expect_error "$tmp/bad-parent/marks: cannot create the folder" "$aam" build "$tmp/pattern.y4m" -o "$tmp/bad/x.aam" \
  --marks-out "$tmp/bad-parent/marks" -q
rm "$tmp/bad-parent"
[ -z "$(ls -A "$tmp/bad")" ] || fail "bad input left files behind: $(ls -A "$tmp/bad")"
echo "aam build: clips built and tracked, the blink chosen, refinement checked, bad input refused"
