#!/bin/bash
# Cuts a clip without re-encoding and checks it: cut_clip.sh VIDEO START_FRAME N OUT.mp4
# START_FRAME must be a key frame and N a length clean_cuts.py prints. The check decodes the clip
# and the same frames of the original and compares every frame's pixels (framemd5, rgb24).
set -euo pipefail
video=$1 start=$2 n=$3 out=$4
rate=$(ffprobe -v error -select_streams v -show_entries stream=r_frame_rate -of csv=p=0 "$video")
at=$(python3 -c "from fractions import Fraction as F; print(float($start / F('$rate')))")
ffmpeg -v error -y -ss "$at" -i "$video" -map 0:v:0 -c copy -an -frames:v "$n" "$out"
frames() { grep -v '^#' | awk -F, '{print $6}'; }
got=$(ffmpeg -v error -i "$out" -f framemd5 -pix_fmt rgb24 - | frames)
want=$(ffmpeg -v error -i "$video" -vf "select=between(n\,$start\,$((start + n - 1)))" -vsync vfr \
    -f framemd5 -pix_fmt rgb24 - | frames)
if [ "$got" != "$want" ]; then
    echo "$out: the clip's frames differ from frames $start..$((start + n - 1)) of $video" >&2
    exit 1
fi
echo "$out: $(echo "$got" | wc -l) frames, identical to frames $start..$((start + n - 1)) of $video"
