#!/usr/bin/env bash
# The main job on the bundled data, from a fresh Debian 12 machine:
#   set up, build, train the single-person set (data/cootes/train, 18 photos), print the mode
#   tables, write the pictures, and rebuild the 4 held-out photos (data/cootes/test) to measure
#   how well the model generalises. Everything goes to OUT (default: out/ in the repository).
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
out=${OUT:-$root/out}
bash "$root/scripts/setup.sh"
BUILD_DIR="$root/build" bash "$root/scripts/build.sh" -DCMAKE_BUILD_TYPE=Release >/dev/null
aam="$root/build/tools/aam"
mkdir -p "$out"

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
echo "pictures: $out/sheets-grey, $out/sheets-colour (mean face, mode sheets, variance plot);"
echo "rebuilds: $out/heldout-grey, $out/heldout-colour (photo | rebuild)"
