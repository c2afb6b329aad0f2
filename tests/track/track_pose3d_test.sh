#!/usr/bin/env bash
# aam-track with a model that has a 3D shape (aam train --3d) reports the head's yaw, pitch and
# roll: in --landmarks-out as a "#pose" line after each frame's (which readers before it skip),
# over OSC as /aam/angles with three floats beside the placement, and in the avatar stream (packet
# version 3), where the player's reader decodes them within the format's step. On the committed
# franck clip and its mirror image (which must turn and roll the other way); the stream's angles
# and versions 4 and 5 change nothing else (the player draws version 2, 3, 4 and 5 streams byte
# for byte alike), only the bytes; a 2D model sends none. aam-play --stream-head shows the face at
# another yaw and pitch. --frontal-c changes c, not the angles, and takes the turn out of c.
# Usage: track_pose3d_test.sh AAM AAM_TRACK AAM_PLAY STREAM_ANGLES_DUMP DATA_DIR
set -euo pipefail
aam=$1
track=$2
play=$3
dump=$4
data=$5
tmp=$(mktemp -d)
listener=
trap '[ -z "$listener" ] || kill "$listener" 2>/dev/null || true; rm -rf "$tmp"' EXIT
# shellcheck source=tests/cli_helpers.sh
source "$(dirname "${BASH_SOURCE[0]}")/../cli_helpers.sh"
export OMP_NUM_THREADS=1
franck=$data/video/franck
"$aam" train "$franck/train" --color --mesh "$franck/triangles.txt" --3d -o "$tmp/f3d.aam" -q >/dev/null 2>&1
"$aam" train "$franck/train" --color --mesh "$franck/triangles.txt" -o "$tmp/f2d.aam" -q >/dev/null 2>&1
"$aam" export "$tmp/f3d.aam" -o "$tmp/f3d.aamq" >/dev/null
ffmpeg -nostdin -loglevel error -i "$franck/clip.mp4" -f yuv4mpegpipe -pix_fmt yuv420p "$tmp/clip.y4m"
ffmpeg -nostdin -loglevel error -i "$franck/clip.mp4" -vf hflip -f yuv4mpegpipe -pix_fmt yuv420p "$tmp/mirror.y4m"
frames=74

# An OSC receiver on a free loopback port: every message's address, type tags and values.
python3 - "$tmp/osc.txt" "$tmp/osc.port" <<'PY' &
import socket, struct, sys
s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
s.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 1 << 20)
s.bind(("127.0.0.1", 0))
open(sys.argv[2] + ".tmp", "w").write(str(s.getsockname()[1]))
import os; os.rename(sys.argv[2] + ".tmp", sys.argv[2])
s.settimeout(20)
def string(b, at):
    end = b.index(b"\0", at)
    return b[at:end].decode(), (end + 4) & ~3
with open(sys.argv[1], "w") as out:
    while True:
        try:
            b = s.recv(65536)
        except socket.timeout:
            break
        address, at = string(b, 0)
        tags, at = string(b, at)
        values = []
        for t in tags[1:]:
            values.append(repr(struct.unpack(">f" if t == "f" else ">i", b[at:at + 4])[0]))
            at += 4
        out.write(" ".join([address, tags] + values) + "\n")
        out.flush()
PY
listener=$!
for _ in $(seq 100); do [ -s "$tmp/osc.port" ] && break; sleep 0.05; done
[ -s "$tmp/osc.port" ] || fail "the OSC receiver did not start"
port=$(cat "$tmp/osc.port")

"$track" "$tmp/f3d.aam" --input "$tmp/clip.y4m" --landmarks-out "$tmp/points.txt" --stream-file "$tmp/v5.aams" \
  --osc "127.0.0.1:$port" 2>"$tmp/track.log" || { cat "$tmp/track.log" >&2; fail "aam-track failed"; }
"$track" "$tmp/f3d.aam" --input "$tmp/mirror.y4m" --landmarks-out "$tmp/mirror.txt" 2>/dev/null
# (at the q a stream with the angles takes by default, so that only the angles differ)
"$track" "$tmp/f3d.aam" --input "$tmp/clip.y4m" --stream-file "$tmp/v2.aams" --stream-version 2 --stream-q 0.2 2>/dev/null
"$track" "$tmp/f3d.aam" --input "$tmp/clip.y4m" --stream-file "$tmp/v3.aams" --stream-version 3 2>/dev/null
"$track" "$tmp/f3d.aam" --input "$tmp/clip.y4m" --stream-file "$tmp/v4.aams" --stream-version 4 2>/dev/null
"$track" "$tmp/f2d.aam" --input "$tmp/clip.y4m" --frames 5 --landmarks-out "$tmp/points2d.txt" --stream-file "$tmp/2d.aams" 2>/dev/null

# --landmarks-out: each frame's line, then its "#pose FRAME YAW PITCH ROLL"; readers that skip
# '#' lines see one line a frame as before.
[ "$(grep -vc '^#' "$tmp/points.txt")" -eq "$frames" ] || fail "points.txt has not one frame line a frame"
awk -v n="$frames" '/^[0-9]/ { f = $1; next } /^#pose / { if ($2 != f || NF != 5) bad = 1; f = ""; poses++ }
  END { exit bad || poses != n }' "$tmp/points.txt" || fail "not one #pose line after each frame's line"
grep -q '^#pose' "$tmp/points2d.txt" && fail "a 2D model's points have angles"
# The clip turns: the yaw spans several degrees, so the mirror check below can fail.
span=$(awk '/^#pose/ { if (n++ == 0 || $3 < lo) lo = $3; if (n == 1 || $3 > hi) hi = $3 } END { print hi - lo }' "$tmp/points.txt")
awk -v s="$span" 'BEGIN { exit !(s > 8) }' || fail "the clip's yaw spans $span degrees only"
# The mirrored clip turns and rolls the other way (within 3 degrees on average, the issue's goal;
# its pitch, which nothing in the shape pins, is only printed: 3 degrees apart here).
paste <(grep '^#pose' "$tmp/points.txt") <(grep '^#pose' "$tmp/mirror.txt") | awk '
  { y += ($3 + $8 < 0 ? -1 : 1) * ($3 + $8); p += ($4 - $9 < 0 ? -1 : 1) * ($4 - $9); r += ($5 + $10 < 0 ? -1 : 1) * ($5 + $10); n++ }
  END { printf "mirrored clip: yaw %.2f, pitch %.2f, roll %.2f degrees from the opposite (mean over %d frames)\n", y / n, p / n, r / n, n
        exit !(n == 74 && y / n < 3 && r / n < 3) }' || fail "the mirrored clip does not turn the other way"
# The file still makes a 3D shape (aam shape3d reads it).
"$aam" shape3d "$tmp/points.txt" --model "$tmp/f3d.aam" >/dev/null 2>"$tmp/shape3d.err" ||
  { cat "$tmp/shape3d.err" >&2; fail "aam shape3d does not read the points with angles"; }

# OSC: per frame /aam/c, the placement /aam/pose (ffffii) and the angles /aam/angles (fff), equal
# to the landmarks' (written to 0.001 degrees).
for _ in $(seq 100); do [ "$(grep -c ',fff ' "$tmp/osc.txt" 2>/dev/null)" -ge "$frames" ] && break; sleep 0.05; done
[ "$(grep -c '^/aam/pose ,ffffii ' "$tmp/osc.txt")" -eq "$frames" ] || fail "not one placement a frame over OSC"
[ "$(grep -c '^/aam/c ' "$tmp/osc.txt")" -eq "$frames" ] || fail "not one /aam/c a frame over OSC"
paste <(grep '^/aam/angles ,fff ' "$tmp/osc.txt") <(grep '^#pose' "$tmp/points.txt") | awk '
  { for (i = 0; i < 3; i++) { d = $(3 + i) - $(8 + i); if (d < 0) d = -d; if (d > 0.002) bad = 1 } n++ }
  END { exit bad || n != 74 }' || fail "the OSC angles are not the landmarks' ($(grep -c ',fff ' "$tmp/osc.txt") messages)"

# The stream: version 5 packets in a version 6 file, every frame with its angles, each within
# the step (0.5 degrees; the dead band keeps a level until the angle leaves it by a step).
"$dump" "$tmp/f3d.aamq" "$tmp/v5.aams" >"$tmp/v5.txt"
grep -q '^# packet version 5, file version 6, q 0.200' "$tmp/v5.txt" ||
  fail "not a version 5 stream at the angles' q 0.2: $(tail -1 "$tmp/v5.txt")"
"$dump" "$tmp/f3d.aamq" "$tmp/v4.aams" >"$tmp/v4.txt"
grep -q '^# packet version 4, file version 5, q 0.200' "$tmp/v4.txt" || fail "--stream-version 4 is not version 4"
"$dump" "$tmp/f3d.aamq" "$tmp/v3.aams" >"$tmp/v3.txt"
grep -q '^# packet version 3, file version 4, q 0.200' "$tmp/v3.txt" || fail "--stream-version 3 is not version 3"
# Version 4's delta packets are bare (no kind byte, the sequence number in the CRC only): 1-2
# bytes each less, against the key packets' (one every 50 frames) byte more for the flags.
keys=$(( (frames + 49) / 50 ))
saved=$(( $(stat -c %s "$tmp/v3.aams") - $(stat -c %s "$tmp/v4.aams") ))
echo "version 4 against version 3: $saved bytes less over $frames frames ($keys key packets)"
[ "$saved" -ge $(( (frames - keys) * 3 / 2 - keys )) ] && [ "$saved" -le $(( (frames - keys) * 2 - keys )) ] ||
  fail "version 4 saves $saved bytes, not 1.5-2 a delta packet"
# Version 5 leaves the usual settings out of its key packets (this clip's 24 fps is not the
# usual 25: 10 bytes less each) and starts the coder's bits where real calls take them: on this
# real call its values cost less too.
v4_bytes=$(stat -c %s "$tmp/v4.aams")
saved5=$(( v4_bytes - $(stat -c %s "$tmp/v5.aams") ))
echo "version 5 against version 4: $saved5 bytes less over $frames frames (of $v4_bytes; $(( keys * 10 )) from the settings)"
[ "$saved5" -gt $(( keys * 10 + frames / 4 )) ] || fail "version 5 saves $saved5 bytes: its values cost as much as version 4's"
paste <(grep -v '^#' "$tmp/v5.txt") <(grep '^#pose' "$tmp/points.txt") | awk '
  { if ($2 != 0 || $3 != 1) bad = 1
    for (i = 0; i < 3; i++) { d = $(4 + i) - $(9 + i); if (d < 0) d = -d; if (d > worst) worst = d } n++ }
  END { printf "stream: the angles received within %.3f degrees of the tracked ones\n", worst; exit bad || n != 74 || worst > 0.501 }' ||
  fail "the stream's angles are not the tracked ones"
"$dump" "$tmp/f3d.aamq" "$tmp/v2.aams" >"$tmp/v2.txt"
grep -q '^# packet version 2, file version 3' "$tmp/v2.txt" || fail "--stream-version 2 is not version 2"
awk '!/^#/ && $3 != 0 { exit 1 }' "$tmp/v2.txt" || fail "a version 2 stream has angles"
# (The 3D shape leaves the 2D model, and so the stream's model fingerprint, as it was.)
"$dump" "$tmp/f3d.aamq" "$tmp/2d.aams" >"$tmp/2d.txt"
grep -q '^# packet version 5, file version 6, q 0.080' "$tmp/2d.txt" ||
  fail "a 2D model does not stream version 5 at q 0.08 by default: $(tail -1 "$tmp/2d.txt")"
# The angles change nothing else: the player draws both streams byte for byte alike.
for v in v2 v3 v4 v5; do
  "$play" --model "$tmp/f3d.aamq" --stream-file "$tmp/$v.aams" -o "$tmp/$v.y4m" -q 2>"$tmp/$v.play" ||
    { cat "$tmp/$v.play" >&2; fail "aam-play does not play the $v stream"; }
done
drawn=$(ffprobe -v error -count_frames -show_entries stream=nb_read_frames -of csv=p=0 "$tmp/v5.y4m")
[ "$drawn" -eq "$frames" ] || fail "aam-play drew $drawn frames of the version 5 stream's $frames"
distinct=$(ffmpeg -nostdin -loglevel error -i "$tmp/v5.y4m" -f framemd5 - | grep -v '^#' | cut -d, -f6 | sort -u | wc -l)
[ "$distinct" -gt 30 ] || fail "the version 5 stream draws only $distinct distinct frames"
for v in v2 v3 v4; do
  cmp -s "$tmp/$v.y4m" "$tmp/v5.y4m" || fail "the version 5 stream draws other frames than $v"
done
# aam-play --stream-head YAW,PITCH shows the sender's face at that yaw and pitch, whatever way it
# was seen: the stream's angles say how c's shape is turned, the model's depths (HEAD_3D) turn it.
# Read back by tracking the drawn avatar again (on a background like the clip's wall): as seen,
# it turns as the clip did; at 0,0 it looks at the camera; at 12,0 (within the 20 photos' turns,
# which the tracker needs) it turns 12 degrees.
for head in off 0,0 12,0; do
  "$play" --model "$tmp/f3d.aamq" --stream-file "$tmp/v5.aams" --stream-head "$head" --background 3c78dc \
    -o "$tmp/head-$head.y4m" -q 2>"$tmp/head.err" || { cat "$tmp/head.err" >&2; fail "--stream-head $head failed"; }
  "$track" "$tmp/f3d.aam" --input "$tmp/head-$head.y4m" --landmarks-out "$tmp/head-$head.txt" 2>/dev/null
done
cmp -s "$tmp/head-off.y4m" "$tmp/head-0,0.y4m" && fail "--stream-head 0,0 draws the frames as seen"
readback() { # POINTS: the mean yaw, the mean |yaw|, and the mean |yaw - the clip's tracked yaw|
  paste <(grep '^#pose' "$tmp/points.txt") <(grep '^#pose' "$1") | awk '
    { d = $8 - $3; a = $8; y += $8; s += (d < 0 ? -d : d); m += (a < 0 ? -a : a); n++ }
    END { if (n != 74) exit 1; printf "%.2f %.2f %.2f\n", y / n, m / n, s / n }'
}
read -r _ _ off_apart < <(readback "$tmp/head-off.txt") || fail "the avatar as seen was not tracked again"
read -r _ front_abs _ < <(readback "$tmp/head-0,0.txt") || fail "the avatar at 0,0 was not tracked again"
read -r turned_mean _ _ < <(readback "$tmp/head-12,0.txt") || fail "the avatar at 12,0 was not tracked again"
clip_abs=$(awk '/^#pose/ { a = $3 < 0 ? -$3 : $3; s += a; n++ } END { printf "%.2f", s / n }' "$tmp/points.txt")
echo "--stream-head: as seen the yaw reads back $off_apart degrees from the clip's; at 0,0 |yaw| $front_abs (the clip $clip_abs); at 12,0 yaw $turned_mean"
awk -v a="$off_apart" -v f="$front_abs" -v c="$clip_abs" -v t="$turned_mean" \
  'BEGIN { exit !(a < 1.5 && f < 2 && f < 0.4 * c && t > 9 && t < 15) }' || fail "--stream-head does not turn the head as asked"
# Live, `--stream-head live`: the stream's face turned to the head another input asks for (here
# stdin's "head 12" while the clip streams in over loopback UDP at its rate).
port=$(python3 -c 'import socket; s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
# (150 frames at 24 fps: room for a slow start under the sanitizers; the sender starts once the
# player says it listens.)
(sleep 0.3; printf 'head 12\n'; sleep 7) | "$play" --model "$tmp/f3d.aamq" --input "stream:$port,stdin" \
  --stream-bind 127.0.0.1 --stream-allow localhost --stream-head live --size 360x288 --background 3c78dc --fps 24 \
  --frames 150 -v -o "$tmp/live.y4m" 2>"$tmp/live.err" &
live_player=$!
for _ in $(seq 200); do grep -q "avatar stream on" "$tmp/live.err" 2>/dev/null && break; sleep 0.05; done
"$track" "$tmp/f3d.aam" --input "$tmp/clip.y4m" --fps 24 --stream "127.0.0.1:$port" 2>/dev/null
wait "$live_player" || { cat "$tmp/live.err" >&2; fail "aam-play --stream-head live failed"; }
received=$(sed -n 's/.*avatar stream: \([0-9]*\) frames received.*/\1/p' "$tmp/live.err")
[ "${received:-0}" -gt 30 ] || fail "the live player received ${received:-no} stream frames: $(cat "$tmp/live.err")"
"$track" "$tmp/f3d.aam" --input "$tmp/live.y4m" --landmarks-out "$tmp/live.txt" 2>/dev/null
live_yaw=$(awk '/^#pose/ { if (++n > 45) { s += $3; k++ } } END { printf "%.2f", s / k }' "$tmp/live.txt")
echo "--stream-head live, stdin asking for yaw 12: the drawn face's yaw reads back $live_yaw (frames 46 on)"
awk -v y="$live_yaw" 'BEGIN { exit !(y > 9 && y < 15) }' || fail "--stream-head live does not turn the head as stdin asks"
expect_error "--stream-head live takes the head from live inputs" \
  "$play" --model "$tmp/f3d.aamq" --stream-file "$tmp/v5.aams" --stream-head live -o "$tmp/x.y4m" -q
"$aam" export "$tmp/f3d.aam" --no-3d -o "$tmp/flat.aamq" >/dev/null
expect_error "flat.aamq: --stream-head needs a model exported with its 3D shape" \
  "$play" --model "$tmp/flat.aamq" --stream-file "$tmp/v5.aams" --stream-head 0,0 -o "$tmp/x.y4m" -q
expect_error "off, live or YAW,PITCH" "$play" --model "$tmp/f3d.aamq" --stream-file "$tmp/v5.aams" --stream-head left -o "$tmp/x.y4m" -q
# --frontal-c (e, the expression at the reference pose: c less its learnt change with the angles):
# the same angles, other c, the turn gone from it; a 2D model refused.
"$track" "$tmp/f3d.aam" --input "$tmp/clip.y4m" --frontal-c --params-out "$tmp/frontal.c" \
  --landmarks-out "$tmp/frontal.txt" 2>/dev/null
"$track" "$tmp/f3d.aam" --input "$tmp/clip.y4m" --params-out "$tmp/seen_all.c" 2>/dev/null
"$track" "$tmp/f3d.aam" --input "$tmp/clip.y4m" --frames 20 --params-out "$tmp/seen.c" 2>/dev/null
cmp -s <(grep '^#pose' "$tmp/points.txt") <(grep '^#pose' "$tmp/frontal.txt") || fail "--frontal-c changed the angles"
paste -d' ' <(head -20 "$tmp/seen.c") <(head -20 "$tmp/frontal.c") | awk '{ h = NF / 2; for (i = 1; i <= h; i++) {
  d = $i - $(i + h); s += d * d } } END { exit !(s > 1) }' || fail "--frontal-c did not change c"
# The turn leaves c: how much of c's motion over the clip a linear function of the angles explains,
# against how much of e's (absolute, c's units squared).
python3 - "$tmp/points.txt" "$tmp/seen_all.c" "$tmp/frontal.c" > "$tmp/apart.txt" <<'PY'
import sys
angles = [list(map(float, l.split()[2:5])) for l in open(sys.argv[1]) if l.startswith('#pose')]
def explained(path):
    rows = [list(map(float, l.split())) for l in open(path)]
    x = [[1.0] + a for a in angles]
    xtx = [[sum(r[i] * r[j] for r in x) for j in range(4)] for i in range(4)]
    total = 0.0
    for k in range(len(rows[0])):
        y = [r[k] for r in rows]
        b = [sum(r[i] * v for r, v in zip(x, y)) for i in range(4)]
        m = [row[:] + [b[i]] for i, row in enumerate(xtx)]
        for i in range(4):
            for r in range(4):
                if r != i:
                    f = m[r][i] / m[i][i]
                    m[r] = [u - f * v for u, v in zip(m[r], m[i])]
        w = [m[i][4] / m[i][i] for i in range(4)]
        mean = sum(y) / len(y)
        fit = [sum(a * b for a, b in zip(r, w)) for r in x]
        total += sum((f - mean) ** 2 for f in fit) / len(y)
    return total
print("%.1f %.1f" % (explained(sys.argv[2]), explained(sys.argv[3])))
PY
read -r of_c of_e < "$tmp/apart.txt"
echo "the angles explain $of_c of c's variance over the clip, $of_e of e's (--frontal-c)"
awk -v c="$of_c" -v e="$of_e" 'BEGIN { exit !(c > 100 && e < 0.4 * c) }' || fail "--frontal-c leaves the turn in c"
expect_error "needs a model with a 3D shape" "$track" "$tmp/f2d.aam" --input "$tmp/clip.y4m" --frontal-c --params-out "$tmp/x.c"
# The board puts the turn back (the .aamq's C_BY_ANGLES), told by the stream (version 4's flag):
# the e stream drawn so is the c stream's drawing within the steps both are sent at; drawn as it
# is (--stream-c seen), the face looks straight on wherever the head turned.
"$aam" inspect "$tmp/f3d.aamq" | grep -q "the expression apart from the pose: C_BY_ANGLES" ||
  fail "the .aamq does not carry c's change with the angles"
"$track" "$tmp/f3d.aam" --input "$tmp/clip.y4m" --frontal-c --stream-file "$tmp/e.aams" 2>/dev/null
"$play" --model "$tmp/f3d.aamq" --stream-file "$tmp/v5.aams" -o "$tmp/drawn-c.y4m" -q
"$play" --model "$tmp/f3d.aamq" --stream-file "$tmp/e.aams" --stream-c seen -o "$tmp/drawn-e.y4m" -q
"$play" --model "$tmp/f3d.aamq" --stream-file "$tmp/e.aams" -o "$tmp/drawn-e-put.y4m" -q
"$play" --model "$tmp/f3d.aamq" --stream-file "$tmp/e.aams" --stream-c expression -o "$tmp/drawn-e-asked.y4m" -q
cmp -s "$tmp/drawn-e-put.y4m" "$tmp/drawn-e-asked.y4m" || fail "the stream's flag does not draw as --stream-c expression"
psnr_y() { ffmpeg -nostdin -i "$1" -i "$2" -lavfi psnr -f null - 2>&1 | sed -n 's/.*PSNR y:\([0-9.inf]*\).*/\1/p' | tail -1; }
put_db=$(psnr_y "$tmp/drawn-c.y4m" "$tmp/drawn-e-put.y4m")
plain_db=$(psnr_y "$tmp/drawn-c.y4m" "$tmp/drawn-e.y4m")
echo "the e stream against the c stream, as drawn: $put_db dB as the stream says, $plain_db dB with --stream-c seen"
awk -v p="$put_db" -v q="$plain_db" 'BEGIN { exit !(p > 28 && q < 22) }' ||
  fail "the player does not put the turn back into the e stream"
"$aam" export "$tmp/f3d.aam" --no-expression-apart -o "$tmp/noapart.aamq" >"$tmp/noapart.txt"
grep -q "the expression apart from the pose: left out (--no-expression-apart)" "$tmp/noapart.txt" ||
  fail "aam export --no-expression-apart does not say so"
expect_error "--stream-c expression needs a model exported with c's change with the head's angles" \
  "$play" --model "$tmp/noapart.aamq" --stream-file "$tmp/e.aams" --stream-c expression -o "$tmp/x.y4m" -q
# A model that cannot put the turn back refuses the e stream rather than draw it straight on.
expect_error "e.aams: the stream sends the expression apart from the head's pose (aam-track --frontal-c), and this model has no C_BY_ANGLES" \
  "$play" --model "$tmp/noapart.aamq" --stream-file "$tmp/e.aams" -o "$tmp/x.y4m" -q
"$play" --model "$tmp/noapart.aamq" --stream-file "$tmp/e.aams" --stream-c seen -o "$tmp/x.y4m" -q ||
  fail "--stream-c seen does not draw the e stream as sent"
expect_error "--frontal-c sends the expression apart from the pose, which only packet version 4 and later can say" \
  "$track" "$tmp/f3d.aam" --input "$tmp/clip.y4m" --frontal-c --stream-file "$tmp/x.aams" --stream-version 3
expect_error "auto, seen or expression" "$play" --model "$tmp/f3d.aamq" --stream-file "$tmp/e.aams" --stream-c frontal -o "$tmp/x.y4m" -q
grep -q "bits a frame" "$tmp/track.log" || fail "no stream summary"
sed -n 's/^aam-track: avatar stream: /stream with the angles: /p' "$tmp/track.log"
echo "aam-track head angles: OK"
