#!/usr/bin/env bash
# The avatar call end to end on one machine (docs/avatar-stream.md, "Latency"): aam-track reads a
# face video at its frame rate, tracks it and sends the avatar stream over UDP on loopback;
# aam-play --input stream:PORT renders it into a Y4M file. Both log CLOCK_MONOTONIC times
# (aam-track --timing-out: when a frame arrived and when it was sent; aam-play --timing-out: when
# each frame was written and how many stream frames it had taken), so the latency of every frame
# from its arrival to its avatar frame written is measured, for a player at 25 and at 100 frames
# a second (at 25 the wait for the player's next frame slot is part of it).
#   scripts/loopback-latency.sh [VIDEO] [OUT_DIR]     (default: the committed franck clip)
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
video=${1:-$root/data/video/franck/clip.mp4}
out=${2:-/tmp/aam-loopback-latency}
tools=${BUILD_DIR:-$root/build}/tools
mkdir -p "$out"
export OMP_NUM_THREADS=1
data=$root/data/video/franck
"$tools/aam" train "$data/train" --color --mesh "$data/triangles.txt" -o "$out/model.aam" -q >/dev/null
"$tools/aam" export "$out/model.aam" -o "$out/model.aamq" >/dev/null
ffmpeg -nostdin -loglevel error -y -i "$video" -f yuv4mpegpipe -pix_fmt yuv420p "$out/video.y4m"
port=$((20000 + $$ % 20000))
for player_fps in 25 100; do
  "$tools/aam-play" --model "$out/model.aamq" --input "stream:$port" --fps "$player_fps" --size 240x240 \
    --timeout 8 -o "$out/avatar.y4m" --timing-out "$out/play-$player_fps.txt" -q &
  player=$!
  sleep 1  # the player listens before the first packet
  "$tools/aam-track" "$out/model.aam" --input "$out/video.y4m" --fps 25 --stream "127.0.0.1:$port" \
    --timing-out "$out/track-$player_fps.txt" 2>"$out/track-$player_fps.log"
  wait "$player"
  # One line a frame that reached the player: arrival -> written, arrival -> sent (ms).
  awk '
    FNR == 1 { file++ }
    /^#/ { next }
    file == 1 && $2 == 1 { arrived[sent] = $3; left[sent] = $4; sent++ }
    file == 2 { while (taken < $2) { written[taken] = $3; taken++ } }
    END { for (k = 0; k < sent; k++) if (k in written) printf "%.3f %.3f\n", (written[k] - arrived[k]) / 1e6, (left[k] - arrived[k]) / 1e6 }' \
    "$out/track-$player_fps.txt" "$out/play-$player_fps.txt" >"$out/latency-$player_fps.txt"
  sent=$(awk '!/^#/ && $2 == 1' "$out/track-$player_fps.txt" | wc -l)
  n=$(wc -l <"$out/latency-$player_fps.txt")
  [ "$n" -gt 0 ] || { echo "player at $player_fps fps: no frame arrived"; exit 1; }
  pick() { cut -d' ' -f"$1" "$out/latency-$player_fps.txt" | sort -g | awk -v n="$n" -v p="$2" 'NR == int(n * p) + 1 || (NR == n && p == 1)'; }
  echo "player at $player_fps fps: $n of $sent sent frames written; arrival -> avatar frame written: median $(pick 1 0.5) ms, p90 $(pick 1 0.9), max $(pick 1 1) (tracking and sending alone: median $(pick 2 0.5) ms)"
done
