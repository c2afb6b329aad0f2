#!/usr/bin/env bash
# aam-track as a user runs it: the committed clip of the FGNet talking face, decoded by ffmpeg on a
# pipe, tracked with the man's own model (trained here from data/video/franck/train). The clip
# stays locked (every frame tracked, one initialisation), a forward-then-backward run ends where
# it started, the outputs are complete and readable, and bad input is refused clearly.
# Usage: track_cli_test.sh AAM AAM_TRACK AAM_PLAY DATA_DIR FAKE_V4L2_LIBRARY
set -euo pipefail
aam=$1
track=$2
play=$3
data=$4
fake_v4l2=$5
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
# shellcheck source=tests/cli_helpers.sh
source "$(dirname "${BASH_SOURCE[0]}")/../cli_helpers.sh"
export OMP_NUM_THREADS=1
clip=$data/video/franck/clip.mp4
[ -f "$clip" ] || fail "no clip at $clip"
"$aam" train "$data/video/franck/train" --color --mesh "$data/video/franck/triangles.txt" -o "$tmp/franck.aam" -q >/dev/null
frames=$(ffprobe -v error -count_frames -select_streams v:0 -show_entries stream=nb_read_frames -of csv=p=0 "$clip")
[ "$frames" -gt 20 ] || fail "the clip has only $frames frames"

ffmpeg -nostdin -loglevel error -i "$clip" -f yuv4mpegpipe -pix_fmt yuv420p "$tmp/clip.y4m"

# The pipe a user writes: ffmpeg -> aam-track --input -. Without --fps a pipe is tracked at its
# own rate (the clip's F24:1), not as fast as it comes: N frames take at least (N-1)/24 s.
rate=$(ffprobe -v error -select_streams v:0 -show_entries stream=r_frame_rate -of csv=p=0 "$clip")
[ "$rate" = "24/1" ] || fail "the clip's rate is $rate, the test expects 24/1"
start_ns=$(date +%s%N)
ffmpeg -nostdin -loglevel error -i "$clip" -f yuv4mpegpipe -pix_fmt yuv420p - |
  "$track" "$tmp/franck.aam" --input - --params-out "$tmp/c.txt" --landmarks-out "$tmp/points.txt" \
    --overlay "$tmp/overlay.y4m" --plot "$tmp/residual.png" -v 2>"$tmp/log.txt" || { cat "$tmp/log.txt" >&2; fail "aam-track failed"; }
piped_ms=$((($(date +%s%N) - start_ns) / 1000000))
echo "the piped clip ($frames frames at 24 fps) took $piped_ms ms"
[ "$piped_ms" -ge $(((frames - 1) * 1000 / 24 - 20)) ] || fail "the piped clip was not tracked at its rate: $piped_ms ms"
grep -q "^aam-track: frame rate 24.000 fps (the Y4M header's F); input paced at 24.000 fps" "$tmp/log.txt" ||
  fail "aam-track -v does not say the pipe's rate: $(grep 'frame rate' "$tmp/log.txt")"
summary=$(tail -1 "$tmp/log.txt")
echo "$summary"
echo "$summary" | grep -qE "^aam-track: $frames frames from standard input: $frames tracked, 0 lost, 1 re-initialisations" ||
  fail "the clip did not stay locked: $summary"
[ "$(wc -l <"$tmp/c.txt")" -eq "$frames" ] || fail "c.txt has not one line a frame"
[ "$(grep -vc '^#' "$tmp/points.txt")" -eq "$frames" ] || fail "points.txt has not one line a frame"
# 68 points: frame, tracked, residual and 136 coordinates a line.
awk '!/^#/ && NF != 139 { bad = 1 } END { exit bad }' "$tmp/points.txt" || fail "points.txt lines are not 139 columns"
overlay_frames=$(ffprobe -v error -count_frames -show_entries stream=nb_read_frames -of csv=p=0 "$tmp/overlay.y4m")
[ "$overlay_frames" -eq "$frames" ] || fail "the overlay has $overlay_frames frames, not $frames"
head -c 8 "$tmp/residual.png" | od -An -tx1 | grep -q "89 50 4e 47" || fail "residual.png is not a PNG"

# Frames with no face (10-13 painted grey) are lost, the others still tracked, and the overlay
# keeps one frame for each: a lost frame as it is on the left (grey), black where a fit's rebuild
# would be.
ffmpeg -nostdin -loglevel error -i "$clip" -vf "drawbox=enable='between(n,10,13)':x=0:y=0:w=iw:h=ih:color=gray:t=fill" \
  -f yuv4mpegpipe -pix_fmt yuv420p "$tmp/gap.y4m"
"$track" "$tmp/franck.aam" --input "$tmp/gap.y4m" --overlay "$tmp/gap-overlay.y4m" 2>"$tmp/gap.log" ||
  { cat "$tmp/gap.log" >&2; fail "aam-track failed on the clip with faceless frames"; }
grep -qE "^aam-track: $frames frames from .*: $((frames - 4)) tracked, 4 lost" "$tmp/gap.log" ||
  fail "the 4 faceless frames are not the ones lost: $(tail -1 "$tmp/gap.log")"
gap_frames=$(ffprobe -v error -count_frames -show_entries stream=nb_read_frames -of csv=p=0 "$tmp/gap-overlay.y4m")
[ "$gap_frames" -eq "$frames" ] || fail "the overlay of the clip with lost frames has $gap_frames frames, not $frames"
ffmpeg -nostdin -loglevel error -i "$tmp/gap-overlay.y4m" -vf "select=eq(n\,11)" -frames:v 1 -f rawvideo -pix_fmt gray \
  "$tmp/lost-frame.gray"
width=$(ffprobe -v error -show_entries stream=width -of csv=p=0 "$tmp/gap-overlay.y4m")
# Mean luma of the left and right halves, below the "lost" label's rows.
halves=$(od -An -v -tu1 -w"$width" "$tmp/lost-frame.gray" | awk -v w="$width" 'NR > 40 {
  for (i = 1; i <= w; ++i) { if (i <= w / 2) l += $i; else r += $i } n += w / 2 }
  END { printf "%.0f %.0f", l / n, r / n }')
read -r left right <<<"$halves"
if [ "$left" -lt 100 ] || [ "$left" -gt 150 ] || [ "$right" -gt 20 ]; then
  fail "a lost frame's overlay is not the grey frame beside black: mean luma $left | $right"
fi

# The parameters play on the device's model: aam-play renders a frame for each line.
"$aam" export "$tmp/franck.aam" -o "$tmp/franck.aamq" >/dev/null
"$play" --model "$tmp/franck.aamq" --params-file "$tmp/c.txt" --size 120x120 -o "$tmp/avatar.y4m" 2>"$tmp/play.log" ||
  { cat "$tmp/play.log" >&2; fail "aam-play did not play the tracked parameters"; }
grep -q "$frames frames 120x120" "$tmp/play.log" || fail "aam-play: $(cat "$tmp/play.log")"

# The stream in a file plays as many frames as were tracked, on this man's model only.
"$track" "$tmp/franck.aam" --input "$tmp/clip.y4m" --stream-file "$tmp/clip.aams" 2>"$tmp/clip-send.log"
"$play" --model "$tmp/franck.aamq" --stream-file "$tmp/clip.aams" --size 96x96 -o "$tmp/from-file.y4m" 2>"$tmp/file.log" ||
  { cat "$tmp/file.log" >&2; fail "the stream file did not play"; }
grep -q "^aam-play: $frames frames 96x96" "$tmp/file.log" || fail "the stream file: $(cat "$tmp/file.log")"
other=$(dirname "$0")/../runtime/fixtures/cootes-colour.aamq
expect_error "stream is for model" "$play" --model "$other" --stream-file "$tmp/clip.aams" -o "$tmp/wrong.y4m"

# The avatar call over loopback: aam-play listens (port 0: a free one, printed with -v), aam-track
# tracks the clip at 25 fps and streams to it; the player must have received every tracked frame
# and refused none.
"$play" --model "$tmp/franck.aamq" --input stream:0 --fps 50 --size 96x96 --timeout 20 -o "$tmp/call.y4m" -v \
  2>"$tmp/call.log" &
player=$!
for _ in $(seq 100); do grep -q "avatar stream on" "$tmp/call.log" && break; sleep 0.1; done
port=$(sed -n 's/.*avatar stream on [0-9.]*:\([0-9]*\).*/\1/p' "$tmp/call.log")
[ -n "$port" ] || { kill "$player"; cat "$tmp/call.log" >&2; fail "aam-play did not say its stream port"; }
"$track" "$tmp/franck.aam" --input "$tmp/clip.y4m" --fps 25 --stream "127.0.0.1:$port" 2>"$tmp/send.log" ||
  { kill "$player"; cat "$tmp/send.log" >&2; fail "aam-track --stream failed"; }
sent=$(sed -n 's/.*avatar stream: \([0-9]*\) frames (\([0-9]*\) held) in.*/\1/p' "$tmp/send.log")
kill -TERM "$player"; wait "$player" || true
received=$(sed -n 's/.*avatar stream: \([0-9]*\) frames received, \([0-9]*\) lost, \([0-9]*\) packets refused.*/\1 \2 \3/p' "$tmp/call.log")
echo "loopback call: $sent frames sent, received/lost/refused: $received"
[ "$received" = "$sent 0 0" ] || { cat "$tmp/call.log" >&2; fail "the loopback call lost frames: sent $sent, got $received"; }

# OSC into aam-play's OSC input: /aam/c moves the face (the player's frames change), /aam/pose is
# taken without a fault. A port from the process id; another run's port in use fails loudly.
osc_port=$((30000 + $$ % 20000))
"$play" --model "$tmp/franck.aamq" --input osc --osc-port "$osc_port" --fps 50 --size 64x64 --timeout 6 \
  -o "$tmp/osc.y4m" -v 2>"$tmp/osc.log" &
player=$!
sleep 1
"$track" "$tmp/franck.aam" --input "$tmp/clip.y4m" --fps 25 --osc "127.0.0.1:$osc_port" 2>"$tmp/osc-send.log" ||
  { kill "$player"; cat "$tmp/osc-send.log" >&2; fail "aam-track --osc failed"; }
wait "$player" || { cat "$tmp/osc.log" >&2; fail "aam-play --input osc failed"; }
grep -q " 0 bad OSC packets skipped" "$tmp/osc.log" || { cat "$tmp/osc.log" >&2; fail "OSC faults"; }
distinct=$(ffmpeg -nostdin -loglevel error -i "$tmp/osc.y4m" -f framemd5 - | grep -v '^#' | cut -d, -f6 | sort -u | wc -l)
echo "OSC: aam-play wrote $distinct distinct frames"
[ "$distinct" -gt 20 ] || fail "the OSC parameters did not move the face ($distinct distinct frames)"

# A V4L2 camera: the project's fake device (LD_PRELOAD) serving a recording of the man; then one
# that vanishes at its third frame (EIO, then ENODEV): a clear error naming the device, the two
# frames tracked before it kept.
fake_env=(env LD_PRELOAD="$fake_v4l2" AAM_FAKE_V4L2_DEVICE=/dev/video7
          AAM_FAKE_V4L2_RECORDING="$(dirname "$0")/../capture/fixtures/franck_yuyv.aamrec"
          ASAN_OPTIONS="${ASAN_OPTIONS:+$ASAN_OPTIONS:}verify_asan_link_order=0")
"${fake_env[@]}" "$track" "$tmp/franck.aam" --device /dev/video7 --frames 4 2>"$tmp/dev.log" ||
  { cat "$tmp/dev.log" >&2; fail "aam-track --device failed"; }
grep -q "4 frames from /dev/video7: 4 tracked, 0 lost" "$tmp/dev.log" || fail "--device: $(cat "$tmp/dev.log")"
# The stream's frame rate is the camera's (the fake's timeperframe is 1/30 s, or 1/N with
# AAM_FAKE_V4L2_FPS=N), not 25: in the stream file's header (u16 1/100 fps at offset 17) and in
# the Y4M aam-play writes from it. A recording's is its timestamps' (the fixtures: 33.3 ms apart).
centi_fps() { od -An -tu2 -j17 -N2 "$1" | tr -d ' '; }
for cam_fps in 30 15; do
  "${fake_env[@]}" AAM_FAKE_V4L2_FPS=$cam_fps "$track" "$tmp/franck.aam" --device /dev/video7 --frames 4 \
    --stream-file "$tmp/cam$cam_fps.aams" -v 2>"$tmp/cam.log" || { cat "$tmp/cam.log" >&2; fail "--device --stream-file failed"; }
  grep -q "frame rate $cam_fps.000 fps (the camera's negotiated rate)" "$tmp/cam.log" ||
    fail "a $cam_fps fps camera: $(grep 'frame rate' "$tmp/cam.log")"
  [ "$(centi_fps "$tmp/cam$cam_fps.aams")" = "${cam_fps}00" ] || fail "a $cam_fps fps camera's stream says $(centi_fps "$tmp/cam$cam_fps.aams")/100 fps"
done
"$play" --model "$tmp/franck.aamq" --stream-file "$tmp/cam30.aams" --size 32x32 -o "$tmp/cam30.y4m" 2>"$tmp/cam-play.log" ||
  { cat "$tmp/cam-play.log" >&2; fail "the camera's stream did not play"; }
head -1 "$tmp/cam30.y4m" | grep -q " F30:1 " || fail "the 30 fps camera's call plays as $(head -1 "$tmp/cam30.y4m")"
"$track" "$tmp/franck.aam" --replay "$(dirname "$0")/../capture/fixtures/franck_yuyv.aamrec" --stream-file "$tmp/rec.aams" \
  -v 2>"$tmp/rec.log" || { cat "$tmp/rec.log" >&2; fail "--replay --stream-file failed"; }
grep -q "frame rate 30.000 fps (the recording's timestamps)" "$tmp/rec.log" || fail "a recording: $(grep 'frame rate' "$tmp/rec.log")"
[ "$(centi_fps "$tmp/rec.aams")" = 3000 ] || fail "the recording's stream says $(centi_fps "$tmp/rec.aams")/100 fps"
[ "$(centi_fps "$tmp/clip.aams")" = 2400 ] || fail "the Y4M file's stream says $(centi_fps "$tmp/clip.aams")/100 fps"
if "${fake_env[@]}" AAM_FAKE_V4L2_FAULTS=eio@2 "$track" "$tmp/franck.aam" --device /dev/video7 \
     --params-out "$tmp/vanished.txt" 2>"$tmp/err"; then fail "a vanished camera did not fail the run"; fi
grep -q "/dev/video7" "$tmp/err" || fail "the vanished camera's error does not name it: $(cat "$tmp/err")"
[ "$(wc -l <"$tmp/vanished.txt")" -eq 2 ] || fail "the frames before the camera vanished were not kept"

# The capture frontends' recordings (the same man's photos from data/franck, 160x128), YUYV and
# MJPEG: all four frames tracked.
for rec in franck_yuyv franck_mjpeg; do
  "$track" "$tmp/franck.aam" --replay "$(dirname "$0")/../capture/fixtures/$rec.aamrec" 2>"$tmp/rec.log"
  grep -q "4 frames from .*: 4 tracked, 0 lost" "$tmp/rec.log" || fail "$rec: $(cat "$tmp/rec.log")"
done

# Forward then backward through the clip: with no ground truth, the end must come back to the start.
ffmpeg -nostdin -loglevel error -i "$clip" -filter_complex "[0:v]split[a][b];[b]reverse[r];[a][r]concat=n=2:v=1" \
  -f yuv4mpegpipe -pix_fmt yuv420p - | "$track" "$tmp/franck.aam" --input - --fps 0 --landmarks-out "$tmp/fb.txt" 2>"$tmp/fb.log"
drift=$(awk '!/^#/ { n++; if (n == 1) for (i = 4; i <= NF; i++) first[i] = $i; for (i = 4; i <= NF; i++) last[i] = $i }
  END { s = 0; for (i = 4; i <= NF; i += 2) { dx = last[i] - first[i]; dy = last[i+1] - first[i+1]; s += sqrt(dx*dx + dy*dy) }
        printf "%.2f", s / ((NF - 3) / 2) }' "$tmp/fb.txt")
echo "forward-backward over $((2 * frames)) frames: the last frame's points are $drift px from the first's"
awk -v d="$drift" 'BEGIN { exit !(d < 2.0) }' || fail "forward-backward drift $drift px"

# Bad input: no input, two inputs, a photo instead of Y4M, a truncated stream, a missing model.
expect_error "give one input" "$track" "$tmp/franck.aam"
expect_error "give one input" "$track" "$tmp/franck.aam" --input a.y4m --replay b.aamrec
frames_png=("$data"/video/franck/train/*.png)
expect_error "not a Y4M stream" "$track" "$tmp/franck.aam" --input "${frames_png[0]}"
ffmpeg -nostdin -loglevel error -i "$clip" -frames:v 3 -f yuv4mpegpipe -pix_fmt yuv420p "$tmp/three.y4m"
head -c $(($(stat -c %s "$tmp/three.y4m") - 1000)) "$tmp/three.y4m" >"$tmp/cut.y4m"
# A stream cut inside frame 2: the run fails naming the file, frame and byte, and keeps the two
# whole frames' results (as a camera that vanishes keeps what was tracked before).
expect_error "frame 2 at byte" "$track" "$tmp/franck.aam" --input "$tmp/cut.y4m" --params-out "$tmp/cut.txt"
[ "$(wc -l <"$tmp/cut.txt")" -eq 2 ] || fail "the cut stream's two whole frames are not in --params-out"
grep -q "the 2 frames before it are in the outputs" "$tmp/err" || fail "no word of the kept frames: $(cat "$tmp/err")"
# An output that cannot be written (a folder) is refused before any frame, leaving nothing.
mkdir "$tmp/a-folder"
expect_error "a-folder" "$track" "$tmp/franck.aam" --input "$tmp/three.y4m" --params-out "$tmp/a-folder"
expect_error "-pix_fmt yuv420p" sh -c "ffmpeg -nostdin -loglevel error -i '$clip' -frames:v 2 -f yuv4mpegpipe -pix_fmt yuv422p - | '$track' '$tmp/franck.aam' --input -"
expect_error "cannot open" "$track" "$tmp/missing.aam" --input "$tmp/three.y4m"
echo "aam-track CLI: all checks passed"
