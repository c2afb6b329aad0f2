#!/usr/bin/env bash
# aam-hand-marks (tools/bench/hand_marks.cpp), the measure behind docs/build.md's comparison with
# independent hand marks: on the bundled man's photos, dlib's points and a model built from them
# land a few pixels from his hand marks at the eye and mouth corners, mostly by each point's
# fixed offset (so the error with the offset taken out is the smaller); the fits refined by the
# point regressor trained on the build's marks miss less of what is left than dlib's own points;
# bad point pairs are refused naming what is wrong.
# Under the sanitizers (AAM_TEST_UNDER_SANITIZERS=1, set by tests/builder.cmake), where dlib runs
# about 5 times slower, the model is built from the 18 training photos and measured on the 4
# held-out ones: the same code, too few photos for the comparison of the figures.
# Usage: hand_marks_test.sh AAM AAM_HAND_MARKS DATA_DIR
set -euo pipefail
aam=$1
hand_marks=$2
data=$3
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
# shellcheck source=tests/cli_helpers.sh
source "$(dirname "${BASH_SOURCE[0]}")/../cli_helpers.sh"
export OMP_NUM_THREADS=1

mkdir "$tmp/photos"
if [ "${AAM_TEST_UNDER_SANITIZERS:-0}" = 1 ]; then
  built_from=$data/cootes/train photos=4
  ln -s "$data"/cootes/test/* "$tmp/photos"/
else
  built_from=$tmp/photos photos=22
  ln -s "$data"/cootes/train/* "$data"/cootes/test/* "$tmp/photos"/
fi
"$aam" build "$built_from" -o "$tmp/built.aam" --marks-out "$tmp/marks" -q >/dev/null
"$hand_marks" "$tmp/built.aam" "$tmp/photos" --refine "$tmp/marks" >"$tmp/table" 2>"$tmp/err"
cat "$tmp/table"
grep -q "^$photos photos of .*found a face in $photos; the model's fits: " "$tmp/table" || fail "not every photo measured"
if [ "$photos" = 4 ]; then
  grep -q "^fits, refined  *4 " "$tmp/table" || fail "no refined fits measured"
  expect_error "--pairs: '68:1' is not GENERIC:HAND" "$hand_marks" "$tmp/built.aam" "$tmp/photos" --pairs 68:1
  echo "hand marks test passed (under the sanitizers: 4 photos)"
  exit 0
fi
grep -q "the model's fits: 0 lost" "$tmp/table" || fail "a fit was lost"
# row LABEL: "n all de-meaned" of that row of the table.
row() { sed -n -E "s/^$1 +([0-9]+) .* ([0-9.]+) px +([0-9.]+) px\$/\1 \2 \3/p" "$tmp/table"; }
read -r n_dlib all_dlib demeaned_dlib <<<"$(row landmarker)"
read -r n_fit all_fit demeaned_fit <<<"$(row "model's fits")"
read -r n_ref all_ref demeaned_ref <<<"$(row "fits, refined")"
[ "$n_dlib" = 22 ] && [ "$n_fit" = 22 ] && [ "$n_ref" = 22 ] || fail "rows of 22 photos expected"
awk -v a="$all_dlib" -v d="$demeaned_dlib" -v fa="$all_fit" -v fd="$demeaned_fit" -v ra="$all_ref" -v rd="$demeaned_ref" 'BEGIN {
  # A few pixels off at a face 238 px wide, not a lost face; the offset is most of it.
  if (a < 2 || a > 8 || fa < 2 || fa > 8 || ra < 2 || ra > 8) { print "FAIL: errors out of 2..8 px" > "/dev/stderr"; exit 1 }
  if (d >= 0.7 * a || fd >= 0.7 * fa || rd >= 0.7 * ra) { print "FAIL: the offsets are not most of the error" > "/dev/stderr"; exit 1 }
  if (rd >= d) { print "FAIL: the refined fits miss no less than dlib once the offsets are out" > "/dev/stderr"; exit 1 }
}' || fail "figures: dlib $all_dlib/$demeaned_dlib, fits $all_fit/$demeaned_fit, refined $all_ref/$demeaned_ref"
grep -q "point regressor: trained on 19 marked photos" "$tmp/err" || fail "the regressor did not train on the build's 19 photos"

expect_error "--pairs: '36-10' is not GENERIC:HAND" "$hand_marks" "$tmp/built.aam" "$tmp/photos" --pairs 36-10
expect_error "--pairs: '68:1' is not GENERIC:HAND" "$hand_marks" "$tmp/built.aam" "$tmp/photos" --pairs 68:1
expect_error "107_0764.pts: has 58 points; --pairs names point 58" "$hand_marks" "$tmp/built.aam" "$tmp/photos" --pairs 36:58
"$aam" train "$data/cootes/train" -o "$tmp/cootes58.aam" -q >/dev/null
expect_error "cootes58.aam: a model of 58 points" "$hand_marks" "$tmp/cootes58.aam" "$tmp/photos"
echo "hand marks test passed"
