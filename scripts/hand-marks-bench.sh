#!/usr/bin/env bash
# `aam build` against independent hand marks (docs/build.md): the bundled man's 22 photos
# (data/cootes, train and test together) as a folder, a model built from them with no marks, and
# then, at the points both schemes share (eye and mouth corners), how far from his hand marks
# dlib's own points are, the built model's fits from the automatic start, and those fits refined
# by the point regressor trained on the build's marks (`aam fit --refine`). Each with the
# schemes' mean offset taken out too: what is left of each photo's own miss.
#   scripts/hand-marks-bench.sh [OUT_DIR] [PHOTOS_DIR]    (BUILD_OPTS: extra options for aam build)
# A benchmark that prints figures, not a test. Needs a build.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
out=${1:-/tmp/aam-hand-marks-bench}
tools=${BUILD_DIR:-$root/build}/tools
for t in aam aam-hand-marks; do
  [ -x "$tools/$t" ] || { echo "build first: $tools/$t is missing" >&2; exit 1; }
done
read -r -a build_opts <<<"${BUILD_OPTS:-}"
mkdir -p "$out"
photos=${2:-}
if [ -z "$photos" ]; then  # the bundled photos, train and test in one folder
  photos=$out/photos
  rm -rf "$photos" && mkdir -p "$photos"
  ln -s "$root"/data/cootes/train/* "$root"/data/cootes/test/* "$photos"/
fi
export OMP_NUM_THREADS=1
rm -rf "$out/marks"
"$tools/aam" build "$photos" -o "$out/built.aam" --marks-out "$out/marks" -q "${build_opts[@]}" >"$out/build.txt"
echo "aam build $photos: $(grep '^chose' "$out/build.txt" | cut -d';' -f1); $(grep '^trained on' "$out/build.txt")"
"$tools/aam-hand-marks" "$out/built.aam" "$photos" --refine "$out/marks"
