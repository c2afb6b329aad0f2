#!/usr/bin/env bash
# The avatar call in another light, as a second day's webcam take is: the committed franck clip
# made darker, less contrasted and warmer by ffmpeg (the face, its motion and its size stay the
# real ones), with the face hidden for 10 frames (a hand, a camera covered). The man's model,
# trained on the clip's own light, tracks it into an avatar stream; aam-play renders the stream
# at the sender's frame size and pose. With the light in the stream the avatar is measurably
# closer to the real face than without it; every frame keeps its slot (the hidden ones held),
# so the recorded call is as long as its source; a version 1 stream (for older players) plays
# too, in the model's own light.
# Usage: call_light_test.sh AAM AAM_TRACK AAM_PLAY AAM_FACE_PSNR DATA_DIR
set -euo pipefail
aam=$1
track=$2
play=$3
face_psnr=$4
data=$5
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
# shellcheck source=tests/cli_helpers.sh
source "$(dirname "${BASH_SOURCE[0]}")/../cli_helpers.sh"
export OMP_NUM_THREADS=1
clip=$data/video/franck/clip.mp4
"$aam" train "$data/video/franck/train" --color --mesh "$data/video/franck/triangles.txt" -o "$tmp/franck.aam" -q >/dev/null
"$aam" export "$tmp/franck.aam" -o "$tmp/franck.aamq" >/dev/null
ffmpeg -nostdin -loglevel error -i "$clip" \
  -vf "eq=brightness=-0.07:contrast=0.8,colorbalance=rm=0.12:bm=-0.12,drawbox=enable='between(n,40,49)':x=0:y=0:w=iw:h=ih:color=gray:t=fill" \
  -f yuv4mpegpipe -pix_fmt yuv420p "$tmp/other-day.y4m"
frames=$(ffprobe -v error -count_frames -select_streams v:0 -show_entries stream=nb_read_frames -of csv=p=0 "$tmp/other-day.y4m")
size=$(head -c 100 "$tmp/other-day.y4m" | head -1 | sed -E 's/.* W([0-9]+) H([0-9]+) .*/\1x\2/')

measure() {  # NAME TRACK_OPTIONS...: tracks, plays, prints the face PSNR
  local name=$1
  shift
  "$track" "$tmp/franck.aam" --input "$tmp/other-day.y4m" --stream-file "$tmp/$name.aams" \
    --landmarks-out "$tmp/points.txt" "$@" 2>"$tmp/$name-track.log" || { cat "$tmp/$name-track.log" >&2; fail "aam-track failed ($name)"; }
  grep -q "avatar stream: $frames frames (10 held)" "$tmp/$name-track.log" ||
    fail "$name: the stream does not keep every frame, the 10 hidden ones held: $(grep 'avatar stream' "$tmp/$name-track.log")"
  "$play" --model "$tmp/franck.aamq" --stream-file "$tmp/$name.aams" --size "$size" --background 00ff00 \
    -o "$tmp/$name.y4m" -q 2>"$tmp/$name-play.log" || { cat "$tmp/$name-play.log" >&2; fail "aam-play failed ($name)"; }
  local played
  played=$(ffprobe -v error -count_frames -show_entries stream=nb_read_frames -of csv=p=0 "$tmp/$name.y4m")
  [ "$played" -eq "$frames" ] || fail "$name: the call plays $played frames of its source's $frames"
  "$face_psnr" "$tmp/other-day.y4m" "$tmp/$name.y4m" "$tmp/points.txt" --cover "$tmp/$name.y4m" |
    sed -n 's/^face PSNR \([0-9.]*\) dB.*/\1/p'
}

# The model on its own video's light, the mark to come within 1 dB of.
ffmpeg -nostdin -loglevel error -i "$clip" -f yuv4mpegpipe -pix_fmt yuv420p "$tmp/own.y4m"
"$track" "$tmp/franck.aam" --input "$tmp/own.y4m" --stream-file "$tmp/own.aams" --landmarks-out "$tmp/own.txt" 2>"$tmp/own.log"
"$play" --model "$tmp/franck.aamq" --stream-file "$tmp/own.aams" --size "$size" --background 00ff00 -o "$tmp/own-avatar.y4m" -q
own=$("$face_psnr" "$tmp/own.y4m" "$tmp/own-avatar.y4m" "$tmp/own.txt" --cover "$tmp/own-avatar.y4m" |
  sed -n 's/^face PSNR \([0-9.]*\) dB.*/\1/p')
lit=$(measure lit)
unlit=$(measure unlit --stream-light false)
old=$(measure old --stream-version 1)
echo "face PSNR in another light: $lit dB with the light in the stream, $unlit dB without, $old dB as version 1; $own dB on the clip's own light"
awk -v a="$lit" -v b="$own" 'BEGIN { exit !(a >= b - 1) }' || fail "in another light the avatar is not within 1 dB of its own video's ($lit against $own)"
awk -v a="$lit" -v b="$unlit" 'BEGIN { exit !(a >= b + 2) }' || fail "the light in the stream gains under 2 dB ($lit against $unlit)"
awk -v a="$old" -v b="$unlit" 'BEGIN { exit !(a > b - 0.05 && a < b + 0.05) }' || fail "a version 1 stream is not drawn in the model's own light ($old against $unlit)"
# Without the light, the player draws the model's light whatever the stream says.
"$play" --model "$tmp/franck.aamq" --stream-file "$tmp/lit.aams" --size "$size" --background 00ff00 --stream-light false \
  -o "$tmp/lit-off.y4m" -q
cmp -s "$tmp/lit-off.y4m" "$tmp/unlit.y4m" || fail "--stream-light false does not draw the model's own light"

# A face that jumps for one frame (frame 30 of the clip spliced in 80 px to the right, as a cut
# in a video is): the tracker follows it there and back, and both fits are held, not sent (the
# receiver never draws the face in a place it was for 1/24 s); with the jump test off they go out.
ffmpeg -nostdin -loglevel error -i "$clip" \
  -filter_complex "[0]split[a][b];[b]crop=iw-80:ih:0:0,pad=iw+80:ih:80:0[s];[a][s]overlay=enable='eq(n\,30)'" \
  -f yuv4mpegpipe -pix_fmt yuv420p "$tmp/jump.y4m"
"$track" "$tmp/franck.aam" --input "$tmp/jump.y4m" --stream-file "$tmp/jump.aams" 2>"$tmp/jump.log"
grep -q "2 converged fits held as doubtful (2 jumps" "$tmp/jump.log" || fail "the jump was not held: $(cat "$tmp/jump.log")"
grep -q "avatar stream: $frames frames (2 held)" "$tmp/jump.log" || fail "the jump's frames are not the held ones: $(cat "$tmp/jump.log")"
"$track" "$tmp/franck.aam" --input "$tmp/jump.y4m" --stream-file "$tmp/jump.aams" --doubt-jump 100 2>"$tmp/jump.log"
grep -q "avatar stream: $frames frames (0 held)" "$tmp/jump.log" || fail "--doubt-jump 100 still holds: $(cat "$tmp/jump.log")"
echo "ok"
