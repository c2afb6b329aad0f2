#!/bin/bash
# Decodes frames of a video exactly (ffmpeg's own decode, lossless PNG named by the 0-based frame
# index) into a folder: extract.sh VIDEO OUT_DIR INDEX...
# `-pred mixed -compression_level 9` only packs the PNG tighter (about 37% smaller here); the
# pixels are the same as the plain `ffmpeg -i V -vf "select=eq(n\,K)" -vsync vfr -frames:v 1`.
set -euo pipefail
video=$1 out=$2
shift 2
mkdir -p "$out"
for k in "$@"; do
    name=$(printf 'frame_%05d.png' "$k")
    ffmpeg -v error -y -i "$video" -vf "select=eq(n\,$k)" -vsync vfr -frames:v 1 \
        -pred mixed -compression_level 9 "$out/$name"
done
