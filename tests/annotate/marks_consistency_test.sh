#!/usr/bin/env bash
# aam-marks-consistency on the bundled man's photos: --again compares a second marking of the same
# photos point by point (a copy whose marks are all moved by (3, 4) px is 5 px off everywhere; the
# photos' own marks 0 px), refuses a folder with none of the same photos, a missing folder, a
# count that is not a positive number and two measures at once, and the pair and median
# measures run and report a mean within what docs/annotate.md gives.
# Usage: marks_consistency_test.sh AAM_MARKS_CONSISTENCY DATA_DIR
set -euo pipefail
tool=$1
data=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
# shellcheck source=tests/cli_helpers.sh
source "$(dirname "${BASH_SOURCE[0]}")/../cli_helpers.sh"

mkdir "$tmp/again"
for stem in 107_0764 107_0766 107_0779; do
  cp "$data/cootes/train/$stem.png" "$tmp/again/"
  awk 'NR <= 3 || /}/ { print; next } { printf "%.7f %.7f\n", $1 + 3, $2 + 4 }' "$data/cootes/train/$stem.pts" \
    >"$tmp/again/$stem.pts"
done
"$tool" "$data/cootes/train" --again "$tmp/again" >"$tmp/moved.txt"
grep -qx "3 photos marked twice: the second marks against the first:" "$tmp/moved.txt" || fail "$(cat "$tmp/moved.txt")"
grep -qx "all: mean 5.00 px over 174 points, 100% more than 2 px apart" "$tmp/moved.txt" ||
  fail "marks moved by (3, 4) px: $(tail -1 "$tmp/moved.txt")"
grep -qx "jaw: mean 5.00 px, median 5.00 px over 39 points, 100% more than 2 px apart" "$tmp/moved.txt" ||
  fail "the jaw's 13 points of 3 photos: $(cat "$tmp/moved.txt")"

"$tool" "$data/cootes/train" --again "$data/cootes/train" >"$tmp/same.txt"
grep -qx "all: mean 0.00 px over 1044 points, 0% more than 2 px apart" "$tmp/same.txt" || fail "$(tail -1 "$tmp/same.txt")"

expect_error "$data/cootes/test: no marked photo there has the name of one" "$tool" "$data/cootes/train" --again "$data/cootes/test"
expect_error "--from: Value 0 not in range" "$tool" "$data/cootes/train" --from 0
expect_error "--from: Value abc not in range" "$tool" "$data/cootes/train" --from abc
expect_error "excludes --again" "$tool" "$data/cootes/train" --from 3 --again "$tmp/again"
expect_error "Directory does not exist: $tmp/none" "$tool" "$data/cootes/train" --again "$tmp/none"
expect_error "every photo needs the same points" "$tool" "$data/cootes/train" "$data/video/franck/train"

# The measures themselves, on the real photos: a mean of 2-5 px (3.41 and 3.30 px in docs/annotate.md).
for mode in "" "--from 3"; do
  # shellcheck disable=SC2086 # $mode is empty or two words
  "$tool" "$data/cootes/train" "$data/cootes/test" $mode >"$tmp/measure.txt"
  mean=$(sed -n 's/^all: mean \([0-9.]*\) px over \([0-9]*\) carried marks.*/\1/p' "$tmp/measure.txt")
  [ -n "$mean" ] || fail "no overall figure${mode:+ with $mode}: $(tail -1 "$tmp/measure.txt")"
  awk -v m="$mean" 'BEGIN { exit !(m >= 2 && m <= 5) }' || fail "mean ${mean} px${mode:+ with $mode} is not 2-5 px"
  echo "aam-marks-consistency ${mode:-(pairs)}: $(tail -1 "$tmp/measure.txt")"
done
echo "aam-marks-consistency: ok"
