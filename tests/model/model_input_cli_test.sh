#!/usr/bin/env bash
# What a person hands the trainer's tools by mistake, or that is hostile, gets a clear answer
# naming the file (issue 22): an exported .aamq (inspected, or refused with a hint where a .aam
# is wanted), a folder, a large file that is no model, a photo far too large or too small, a start
# far outside the photo, an empty box, an expression the exported model does not hold, an output
# folder that does not exist. Usage: model_input_cli_test.sh AAM AAM_PLAY DATA_DIR
set -euo pipefail
aam=$1
play=$2
data=$3
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
# shellcheck source=tests/cli_helpers.sh
source "$(dirname "${BASH_SOURCE[0]}")/../cli_helpers.sh"
export OMP_NUM_THREADS=1
photo=$data/cootes/test/107_0782.png
marks=$data/cootes/test/107_0782.pts
# within KB command...: runs the command within that much address space, so a test of what used
# to take gigabytes fails by running out instead of loading the machine. Not under ASan, which
# needs far more address space than the limit leaves.
within() {
  local kb=$1; shift
  if [[ $(ldd "$aam") == *libasan* ]]; then "$@"; else bash -c "ulimit -v $kb; exec \"\$0\" \"\$@\"" "$@"; fi
}

"$aam" train "$data/cootes/train" -o "$tmp/m.aam" -q >"$tmp/train.txt"
"$aam" expression add "$tmp/m.aam" smile "$data/cootes/test/107_0788.png" "$data/cootes/test/107_0788.pts" >"$tmp/out"
"$aam" export "$tmp/m.aam" -o "$tmp/m.aamq" >"$tmp/export.txt"

# aam inspect reads an exported model too: modes, sizes, expressions, fingerprint, and as JSON.
"$aam" inspect "$tmp/m.aamq" >"$tmp/inspect.txt" || fail "aam inspect refused the .aamq: $(cat "$tmp/inspect.txt")"
for want in "exported device model (.aamq)" "appearance modes" "reference frame" "1 named expressions smile" \
            "fingerprint"; do
  grep -qF "$want" "$tmp/inspect.txt" || { cat "$tmp/inspect.txt" >&2; fail "inspect of the .aamq lacks '$want'"; }
done
"$aam" inspect --json "$tmp/m.aamq" >"$tmp/q.json"
"$aam" inspect --json "$tmp/m.aam" >"$tmp/m.json"
grep -q '"kind": "aamq"' "$tmp/q.json" || fail "inspect --json of the .aamq: $(cat "$tmp/q.json")"
grep -q '"kind": "aam"' "$tmp/m.json" || fail "inspect --json of the .aam: $(cat "$tmp/m.json")"
modes() { sed -n 's/.*"appearance_modes": \([0-9]*\).*/\1/p' "$1"; }
fingerprint() { sed -n 's/.*"fingerprint": "\([0-9a-f]*\)".*/\1/p' "$1"; }
{ [ -n "$(modes "$tmp/q.json")" ] && [ "$(modes "$tmp/q.json")" = "$(modes "$tmp/m.json")" ]; } ||
  fail "the .aamq and its .aam do not report the same appearance modes"
# The fingerprint shows which exported model belongs to which trained one (and to their streams).
{ [ -n "$(fingerprint "$tmp/q.json")" ] && [ "$(fingerprint "$tmp/q.json")" = "$(fingerprint "$tmp/m.json")" ]; } ||
  fail "the .aamq's fingerprint is not its .aam's: $(fingerprint "$tmp/q.json") vs $(fingerprint "$tmp/m.json")"
grep -q '"smile"' "$tmp/q.json" || fail "inspect --json of the .aamq lacks its expression"

# An .aamq where the trainer's .aam is wanted says what to give instead.
expect_error "m.aamq: this is an exported device model (.aamq); give the trainer's .aam" "$aam" fit "$tmp/m.aamq" "$photo"

# An expression added after the export: aam-play says the .aamq must be exported again.
"$aam" expression add "$tmp/m.aam" talk "$data/cootes/test/107_0794.png" "$data/cootes/test/107_0794.pts" >"$tmp/out"
hint="the .aamq holds expressions smile; after \`aam expression add\`, export the model again"
printf 'smile\ntalk\n' >"$tmp/lines.txt"
expect_error "'talk' is neither a number nor an expression of the model ($hint)" \
  "$play" --model "$tmp/m.aamq" --params-file "$tmp/lines.txt" --size 64x64 -o "$tmp/lines.y4m"
printf '0 smile\n1 talk 0.5\n' >"$tmp/talk.script"
expect_error "talk.script:2: unknown expression 'talk': $hint" \
  "$play" --model "$tmp/m.aamq" --script "$tmp/talk.script" --frames 2 --size 64x64 -o "$tmp/script.y4m"

# An output in a folder that does not exist is named as such (not "a temporary beside it").
expect_error "$tmp/sub/dir/x.aamq: the folder $tmp/sub/dir does not exist" \
  "$aam" export "$tmp/m.aam" -o "$tmp/sub/dir/x.aamq"

# A folder given as a model.
expect_error "$tmp: is a folder, not a model file" "$aam" inspect "$tmp"
expect_error "$tmp: is a folder, not a model file" "$aam" fit "$tmp" "$photo"

# A 1 GB file that is no model is refused from its first bytes, not read whole first (it took
# 1.1 GB and 5 s): within 300 MB of address space.
truncate -s 1G "$tmp/sparse.aam"
expect_error "sparse.aam: not an aam model file (no AAMMODEL header)" within 300000 "$aam" inspect "$tmp/sparse.aam"

# A PNG of 30000x30000 of one grey (under 1 MB) is refused from its header before decoding
# (decoding and fitting it took 7.1 GB).
python3 - "$tmp/huge.png" <<'EOF'
import struct, sys, zlib
width = height = 30000
def chunk(kind, data):
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))
pack = zlib.compressobj(9)
row = b"\0" * (width + 1)  # filter byte, then grey pixels
idat = b"".join(pack.compress(row) for _ in range(height)) + pack.flush()
with open(sys.argv[1], "wb") as f:
    f.write(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 0, 0, 0, 0)) +
            chunk(b"IDAT", idat) + chunk(b"IEND", b""))
EOF
expect_error "huge.png: the image is 30000x30000 pixels, more than the 100 megapixels a photo may have" \
  within 1500000 "$aam" fit "$tmp/m.aam" "$tmp/huge.png"
# The same from a JPEG's header (a real photo of the bundled man, its header's size rewritten).
ffmpeg -nostdin -loglevel error -i "$photo" "$tmp/photo.jpg"
python3 - "$tmp/photo.jpg" <<'EOF'
import struct, sys
data = bytearray(open(sys.argv[1], "rb").read())
at = 2
while data[at + 1] not in (0xC0, 0xC1, 0xC2):
    at += 2 + struct.unpack(">H", data[at + 2:at + 4])[0]
data[at + 5:at + 9] = struct.pack(">HH", 30000, 30000)
open(sys.argv[1], "wb").write(data)
EOF
expect_error "photo.jpg: the image is 30000x30000 pixels" within 1500000 "$aam" fit "$tmp/m.aam" "$tmp/photo.jpg"

# A photo of 1x1 pixel (cut from the bundled photo): too small to hold the face.
ffmpeg -nostdin -loglevel error -i "$photo" -vf crop=1:1:300:200 "$tmp/tiny.png"
expect_error "tiny.png: the photo (1x1) is too small to hold the face" "$aam" fit "$tmp/m.aam" "$tmp/tiny.png"

# A start far outside the photo: refused naming the file and the point (1e40 crashed the warp).
awk 'NR == 4 { $0 = "1e40 1e40" } { print }' "$marks" >"$tmp/one-far.pts"
expect_error "one-far.pts: point 1 (1e+40, 1e+40) lies far outside the 640x480 photo" \
  "$aam" fit "$tmp/m.aam" "$photo" --init "$tmp/one-far.pts"
awk 'NR > 3 && $0 != "}" { $0 = "1e30 1e30" } { print }' "$marks" >"$tmp/all-far.pts"
expect_error "all-far.pts: point 1 (1e+30, 1e+30) lies far outside" "$aam" fit "$tmp/m.aam" "$photo" --init "$tmp/all-far.pts"
# ... while a start just beside the photo is still fitted (here the marks themselves).
"$aam" fit "$tmp/m.aam" "$photo" --init "$marks" -o "$tmp/from-marks.pts" 2>"$tmp/err" ||
  fail "a start from the photo's own marks was refused: $(cat "$tmp/err")"

# An empty or malformed box is refused, not taken as the automatic start.
expect_error "--box wants X,Y,W,H in photo pixels, got ''" "$aam" fit "$tmp/m.aam" "$photo" --box ''
expect_error "--box wants X,Y,W,H in photo pixels, got '290,115,235'" "$aam" fit "$tmp/m.aam" "$photo" --box 290,115,235
expect_error "--init wants the photo's points file" "$aam" fit "$tmp/m.aam" "$photo" --init ''
echo "model input cli ok"
