#!/bin/bash
# Checks that every committed frame is the exact decode of its video's frame: verify_frames.sh
# VIDEO DIR... compares each DIR/frame_NNNNN.png's pixels (rgb24) with a fresh plain decode.
set -euo pipefail
video=$1
shift
bad=0
for dir in "$@"; do
    for png in "$dir"/frame_*.png; do
        k=$(basename "$png" .png); k=$((10#${k#frame_}))
        want=$(ffmpeg -v error -i "$video" -vf "select=eq(n\,$k)" -vsync vfr -frames:v 1 -f rawvideo -pix_fmt rgb24 - | md5sum)
        have=$(ffmpeg -v error -i "$png" -f rawvideo -pix_fmt rgb24 - | md5sum)
        if [ "$want" != "$have" ]; then echo "DIFFERS: $png"; bad=1; fi
    done
done
[ $bad = 0 ] && echo "all frames exact: $*"
exit $bad
