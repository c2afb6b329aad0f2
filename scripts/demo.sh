#!/usr/bin/env bash
# The main job on the bundled data, from a fresh Debian 12 machine: set up, build, then
#   1. the avatar call, with no clicks: a model of the man in the bundled clip
#      data/video/franck/clip.mp4 built from the video alone (aam build), exported for the device,
#      the clip tracked and sent as the avatar stream (aam-track), the stream played as the
#      receiver draws it (aam-play), and the two side by side (real | avatar) as MP4 and Y4M;
#      then the avatar driven by a keyframe script of the expressions the build named;
#   2. the paper's method on the hand-marked single-person set (data/cootes/train, 18 photos):
#      the mode tables, the pictures, and the 4 held-out photos (data/cootes/test) rebuilt.
# Everything goes to OUT (default: out/ in the repository); the end says where.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
out=${OUT:-$root/out}
bash "$root/scripts/setup.sh"
BUILD_DIR="$root/build" bash "$root/scripts/build.sh" -DCMAKE_BUILD_TYPE=Release >/dev/null
tools="$root/build/tools"
aam="$tools/aam"
mkdir -p "$out"
seconds_since() { awk -v a="$1" -v b="$(date +%s.%N)" 'BEGIN { printf "%.1f", b - a }'; }

clip=$root/data/video/franck/clip.mp4
echo "== the avatar call: a model of the man in $clip, with no marks"
ffmpeg -nostdin -loglevel error -y -i "$clip" -f yuv4mpegpipe -pix_fmt yuv420p "$out/real.y4m"
size=$(head -c 100 "$out/real.y4m" | head -1 | sed -E 's/.* W([0-9]+) H([0-9]+) .*/\1x\2/')
start=$(date +%s.%N)
"$aam" build "$out/real.y4m" -o "$out/franck.aam" --report "$out/franck-build.json" --sheets "$out/sheets-franck" \
  --marks-out "$out/franck-marks" | grep -vE '^picture written'
build_s=$(seconds_since "$start")
"$aam" export "$out/franck.aam" -o "$out/franck.aamq" | tail -n 2
start=$(date +%s.%N)
"$tools/aam-track" "$out/franck.aam" --input "$out/real.y4m" --stream-file "$out/call.aams" \
  --landmarks-out "$out/call-points.txt" 2>"$out/track.log"
track_s=$(seconds_since "$start")
tail -n 2 "$out/track.log"
# The receiver: the stream alone, drawn at the sender's frame size and pose.
"$tools/aam-play" --model "$out/franck.aamq" --stream-file "$out/call.aams" --size "$size" --stream-pose map \
  --background 00ff00 -o "$out/avatar.y4m" -q
psnr=$("$tools/aam-face-psnr" "$out/real.y4m" "$out/avatar.y4m" "$out/call-points.txt" \
  --cover "$out/avatar.y4m" | sed -n 's/^face PSNR \([0-9.]*\) dB.*/\1/p')
kbps=$(sed -n 's/.*bits a frame, \([0-9.]*\) kbit\/s.*/\1/p' "$out/track.log")
# The key-green background marks what the avatar covers for the PSNR; the picture shows it on black.
"$tools/aam-play" --model "$out/franck.aamq" --stream-file "$out/call.aams" --size "$size" --stream-pose map \
  -o "$out/avatar-black.y4m" -q
ffmpeg -nostdin -loglevel error -y -i "$out/real.y4m" -i "$out/avatar-black.y4m" -filter_complex hstack \
  -f yuv4mpegpipe -pix_fmt yuv420p "$out/call-side-by-side.y4m"
ffmpeg -nostdin -loglevel error -y -i "$out/call-side-by-side.y4m" -c:v libx264 -crf 18 -pix_fmt yuv420p \
  "$out/call-side-by-side.mp4"
# The expressions aam build named (open, blink, brows, turn-left, turn-right), in a script.
cat >"$out/expressions.script" <<'SCRIPT'
# The avatar through the expressions aam build took from the video (aam expression list).
0.0 neutral
0.8 open
1.6 neutral
2.2 blink
2.6 neutral
3.4 brows
4.2 turn-left
5.2 turn-right
6.0 neutral
SCRIPT
"$tools/aam-play" --model "$out/franck.aamq" --script "$out/expressions.script" --size "$size" --fps 24 \
  -o "$out/expressions.y4m" -q
ffmpeg -nostdin -loglevel error -y -i "$out/expressions.y4m" -c:v libx264 -crf 18 -pix_fmt yuv420p "$out/expressions.mp4"
echo "built in $build_s s; tracked and sent in $track_s s; the stream: $kbps kbit/s of payload;"
echo "the receiver's avatar $psnr dB inside the face against the real frames"
echo "videos: $out/call-side-by-side.mp4 (and .y4m: real | avatar as the receiver draws it),"
echo "        $out/expressions.mp4 (the expressions script); the frames and marks the build chose: $out/franck-marks"
echo

echo "== grey-level model of data/cootes/train (the paper's method)"
"$aam" train "$root/data/cootes/train" -o "$out/cootes-grey.aam" --report "$out/cootes-grey.json" \
  --sheets "$out/sheets-grey"
echo
echo "== colour model (RGB)"
"$aam" train "$root/data/cootes/train" --color -o "$out/cootes-colour.aam" --report "$out/cootes-colour.json" \
  --sheets "$out/sheets-colour" -q | tail -n 7
echo
echo "== held-out photos (data/cootes/test) rebuilt by the grey model"
"$aam" evaluate "$out/cootes-grey.aam" "$root/data/cootes/test" --out "$out/heldout-grey"
echo
echo "== held-out photos rebuilt by the colour model"
"$aam" evaluate "$out/cootes-colour.aam" "$root/data/cootes/test" --out "$out/heldout-colour"
echo
echo "the avatar: $out/call-side-by-side.mp4, $out/expressions.mp4"
echo "pictures: $out/sheets-franck, $out/sheets-grey, $out/sheets-colour (mean face, mode sheets, variance plot);"
echo "rebuilds: $out/heldout-grey, $out/heldout-colour (photo | rebuild)"
