#!/usr/bin/env bash
# Runs the aam command as a user would on the bundled data and checks outputs, exit codes and
# error messages. Usage: cli_test.sh AAM DATA_DIR
set -euo pipefail
aam=$1
data=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
# shellcheck source=tests/cli_helpers.sh
source "$(dirname "${BASH_SOURCE[0]}")/../cli_helpers.sh"

"$aam" train "$data/cootes/train" -o "$tmp/m.aam" --report "$tmp/r.json" --sheets "$tmp/sheets" -q >"$tmp/train.txt"
grep -q "Shape modes (Table 1)" "$tmp/train.txt" || fail "no shape table"
grep -q "Appearance modes (Table 3)" "$tmp/train.txt" || fail "no appearance table"
for f in mean shape_modes texture_modes appearance_modes variance; do
  head -c 8 "$tmp/sheets/$f.png" | od -An -tx1 | grep -q "89 50 4e 47" || fail "$f.png is not a PNG"
done
grep -q '"cumulative_variance"' "$tmp/r.json" || fail "report lacks cumulative variance"
# Outputs go to files before grep -q reads them: a pipe into grep -q under pipefail fails at random
# when grep exits early and the writer gets SIGPIPE.
"$aam" inspect "$tmp/m.aam" >"$tmp/inspect.txt"
grep -q "format version 1" "$tmp/inspect.txt" || fail "inspect"
"$aam" inspect --json "$tmp/m.aam" >"$tmp/inspect.json"
grep -q '"appearance_modes"' "$tmp/inspect.json" || fail "inspect --json"

"$aam" project "$tmp/m.aam" "$data/cootes/test/107_0782.png" "$data/cootes/test/107_0782.pts" --json \
  -o "$tmp/side.png" >"$tmp/p.json"
for key in shape_rms_px texture_rms psnr_db '"c"'; do grep -q "$key" "$tmp/p.json" || fail "project --json lacks $key"; done
[ -s "$tmp/side.png" ] || fail "no side-by-side picture"
"$aam" evaluate "$tmp/m.aam" "$data/cootes/test" >"$tmp/evaluate.txt"
grep -q "^mean" "$tmp/evaluate.txt" || fail "evaluate"

"$aam" render "$tmp/m.aam" --params 0 -o "$tmp/mean.png" --size 200x160 >/dev/null
[ -s "$tmp/mean.png" ] || fail "render"
printf '0\n# a comment\n10, -5\n' >"$tmp/params.txt"
"$aam" render "$tmp/m.aam" --params-file "$tmp/params.txt" -o "$tmp/frames" >/dev/null
[ -s "$tmp/frames/000002.png" ] || fail "render --params-file"

cp "$tmp/m.aam" "$tmp/e.aam"
"$aam" expression add "$tmp/e.aam" smile "$data/cootes/test/107_0788.png" "$data/cootes/test/107_0788.pts" >/dev/null
"$aam" expression list "$tmp/e.aam" >"$tmp/expressions.txt"
grep -q "^smile " "$tmp/expressions.txt" || fail "expression list"

# Bad input: a clear message naming the file, a non-zero exit, nothing overwritten.
expect_error "no annotated images" "$aam" train "$tmp/sheets" -o "$tmp/x.aam" -q
printf 'version: 1\nn_points: 58\n{\n1 2\n' >"$tmp/broken.pts"
expect_error "broken.pts" "$aam" project "$tmp/m.aam" "$data/cootes/test/107_0782.png" "$tmp/broken.pts"
head -c 1000 "$tmp/m.aam" >"$tmp/short.aam"
expect_error "short.aam" "$aam" inspect "$tmp/short.aam"
expect_error "not a number" "$aam" render "$tmp/m.aam" --params 1,x -o "$tmp/y.png"
expect_error "--sampling" "$aam" train "$data/cootes/train" -o "$tmp/y.aam" --sampling sparse -q
cp "$tmp/m.aam" "$tmp/keep.aam"
expect_error "broken.pts:1:" "$aam" train "$data/cootes/train" -o "$tmp/keep.aam" --mesh "$tmp/broken.pts" -q
cmp -s "$tmp/m.aam" "$tmp/keep.aam" || fail "a failed training run changed the existing model"
[ ! -e "$tmp/x.aam" ] || fail "a failed run left a model behind"
expect_error "value 2 is missing" "$aam" render "$tmp/m.aam" --params 1,,2 -o "$tmp/y.png"

# Copies of one photo: refused before anything is written (two used to crash in the PCA).
mkdir "$tmp/copies"
for i in 0 1; do cp "$data/cootes/train/107_0764.png" "$tmp/copies/c$i.png"; cp "$data/cootes/train/107_0764.pts" "$tmp/copies/c$i.pts"; done
expect_error "copies of one photo" "$aam" train "$tmp/copies" -o "$tmp/copies.aam" -q
[ ! -e "$tmp/copies.aam" ] || fail "a degenerate set left a model behind"

# An output that cannot be written is found before training, so nothing else is written.
small=(--sampling subdivide:0 --face-width 40 --shape-modes 2 --texture-modes 2 --appearance-modes 2 -q)
expect_error "m.aam/r.json: cannot write here" "$aam" train "$data/cootes/train" -o "$tmp/r.aam" --report "$tmp/m.aam/r.json" "${small[@]}"
[ ! -e "$tmp/r.aam" ] || fail "the model was written although the report could not be"
expect_error "no-such-folder/x.aam: cannot write here" "$aam" train "$data/cootes/train" -o "$tmp/no-such-folder/x.aam" "${small[@]}"

# Past the file size limit: a clear error and no temporary file left (SIGXFSZ used to kill it).
cp "$tmp/m.aam" "$tmp/limit.aam"
if (ulimit -f 8; "$aam" train "$data/cootes/train" -o "$tmp/limit.aam" "${small[@]}") >"$tmp/out" 2>"$tmp/err"; then
  fail "a write past the file size limit succeeded"
fi
grep -qF "limit.aam: write error: File too large" "$tmp/err" || { cat "$tmp/err" >&2; fail "no file size message"; }
cmp -s "$tmp/m.aam" "$tmp/limit.aam" || fail "a write past the file size limit changed the existing model"
# Out of memory names the command (it was a bare std::bad_alloc). Not under ASan, which needs
# far more address space than the limit leaves.
if [[ $(ldd "$aam") != *libasan* ]]; then
  expect_error "out of memory in 'aam render" bash -c "ulimit -v 400000; exec \"\$0\" \"\$@\"" \
    "$aam" render "$tmp/m.aam" --params 0 --size 16000x16000 -o "$tmp/big.png"
fi
# An output's temporary is hidden (".NAME.tmp-PID-N", output/output_file.cpp): ls without -a
# would never show one.
leftover=$(find "$tmp" -name '*.tmp-*' -print -quit)
[ -z "$leftover" ] || fail "a temporary file was left behind: $leftover"
echo "cli ok"
