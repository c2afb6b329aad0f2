#!/usr/bin/env bash
# The README's avatar call between two machines, as two network namespaces on this one joined by
# a veth pair: the desktop (namespace A, 10.200.N.1) runs
#   aam-track face.aam --input CLIP.y4m --stream 10.200.N.2:9100
# and the board (namespace B, 10.200.N.2) the README's receiving line with a file instead of the
# panel:
#   aam-play --model face.aamq --input stream:9100 -o call.y4m
# Every frame the board writes must be the mean face (before the first key frame) or one of the
# stream's decoded frames, many of them distinct, and every frame sent must arrive.
#
# What the default must not hear: the same veth also carries 198.51.100.0/24 (TEST-NET-2, RFC
# 5737: documentation addresses no machine has, standing in for a public sender; they exist only
# inside these two namespaces, which have no route anywhere else). A stream from 198.51.100.1
# is ignored unread by the default `--stream-allow local` (counted, never decoded), and heard
# with `--stream-allow 198.51.100.0/24`. OSC: bound to loopback by default, so the desktop's
# packets do not reach it; with --osc-bind 0.0.0.0 the private sender moves the face and the
# TEST-NET one is refused, as for the stream.
#
# Needs root and `ip netns` (exit 77, skipped, otherwise: ctest's SKIP_RETURN_CODE; under CI=true
# as root a missing `ip` or a failing `ip netns add` is a failure instead).
# Usage: two_machines_test.sh AAM AAM_TRACK AAM_PLAY DATA_DIR
set -euo pipefail
aam=$1
track=$2
play=$3
data=$4

# In CI (CI=true), which runs as root, only "not root" may skip: the call must be tested there.
skip() {
  if [ "${CI:-}" = true ] && [ "$(id -u)" -eq 0 ]; then echo "FAIL (CI runs as root, the test must run): $*" >&2; exit 1; fi
  echo "SKIPPED: $*"
  exit 77
}
[ "$(id -u)" -eq 0 ] || skip "the two-machine call test needs root to make network namespaces (running as uid $(id -u))"
command -v ip >/dev/null 2>&1 || skip "no 'ip' command (iproute2) to make network namespaces"
command -v ffmpeg >/dev/null 2>&1 || skip "no ffmpeg to decode the committed clip"

tmp=$(mktemp -d)
# Names unique to this run, so that parallel runs do not collide; the veth's ends are created
# inside the namespaces, so their names are private to them.
id="$$-$RANDOM"
ns_a="aam-call-$id-desktop"
ns_b="aam-call-$id-board"
net=$((10 + $$ % 240))
desktop=10.200.$net.1
board=10.200.$net.2
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill "$p" 2>"$tmp/kill.err" || true; done
  for p in "${pids[@]}"; do wait "$p" 2>"$tmp/kill.err" || true; done
  ip netns del "$ns_a" 2>"$tmp/kill.err" || true
  ip netns del "$ns_b" 2>"$tmp/kill.err" || true
  rm -rf "$tmp"
}
trap cleanup EXIT
# shellcheck source=tests/cli_helpers.sh
source "$(dirname "${BASH_SOURCE[0]}")/../cli_helpers.sh"

if ! ip netns add "$ns_a" 2>"$tmp/netns.err"; then
  skip "ip netns add failed: $(cat "$tmp/netns.err")"
fi
ip netns add "$ns_b"
ip -n "$ns_a" link add veth0 type veth peer name veth0 netns "$ns_b"
ip -n "$ns_a" addr add "$desktop/24" dev veth0
ip -n "$ns_b" addr add "$board/24" dev veth0
ip -n "$ns_a" addr add 198.51.100.1/24 dev veth0
ip -n "$ns_b" addr add 198.51.100.2/24 dev veth0
for ns in "$ns_a" "$ns_b"; do
  ip -n "$ns" link set lo up
  ip -n "$ns" link set veth0 up
done
in_a() { ip netns exec "$ns_a" "$@"; }
in_b() { ip netns exec "$ns_b" "$@"; }
ip -n "$ns_a" route get "$board" | grep -q "dev veth0" || fail "the desktop has no route to $board over the veth"

export OMP_NUM_THREADS=1
# The man of the committed clip and his model, as the tracking tests make them.
"$aam" train "$data/video/franck/train" --color --mesh "$data/video/franck/triangles.txt" -o "$tmp/face.aam" -q \
  >"$tmp/train.log"
"$aam" export "$tmp/face.aam" -o "$tmp/face.aamq" >"$tmp/export.log"
ffmpeg -nostdin -loglevel error -i "$data/video/franck/clip.mp4" -f yuv4mpegpipe -pix_fmt yuv420p "$tmp/clip.y4m"

# The frames the board can show: every decoded frame of the stream (the same tracking written
# to a file: tracking and coding are deterministic), rendered as the live player renders them.
"$track" "$tmp/face.aam" --input "$tmp/clip.y4m" --stream-file "$tmp/ref.aams" 2>"$tmp/ref-track.log"
"$play" --model "$tmp/face.aamq" --stream-file "$tmp/ref.aams" -o "$tmp/ref.y4m" 2>"$tmp/ref-play.log" ||
  { cat "$tmp/ref-play.log" >&2; fail "the reference stream file did not play"; }
frame_md5s() { ffmpeg -nostdin -loglevel error -i "$1" -f framemd5 - | grep -v '^#' | awk -F', *' '{ print $6 }'; }
frame_md5s "$tmp/ref.y4m" | sort -u >"$tmp/ref.md5"

# Starts a player in the board's namespace with the given arguments and waits until it listens.
start_board() {
  local log=$1; shift
  # Not through a shell function: $! must be aam-play itself (ip netns exec execs it), which
  # SIGTERM stops cleanly.
  ip netns exec "$ns_b" "$play" "$@" -v 2>"$log" &
  player=$!
  pids+=("$player")
  # The stream says where it listens; OSC says nothing, but -v's first figures come a second
  # after its socket is open.
  for _ in $(seq 400); do grep -q "avatar stream on\|fps, frame time" "$log" && return 0; sleep 0.05; done
  cat "$log" >&2
  fail "aam-play on the board did not start"
}
stop_board() {
  kill -TERM "$player"
  wait "$player" || { cat "$1" >&2; fail "aam-play on the board failed"; }
}
sent_of() { sed -n 's/.*avatar stream: \([0-9]*\) frames ([0-9]* held) in \([0-9]*\) packets.*/\1 \2/p' "$1"; }
received_of() {
  sed -n 's/.*avatar stream: \([0-9]*\) frames received, \([0-9]*\) lost, \([0-9]*\) packets refused.*/\1 \2 \3/p' "$1"
}

# 1. The README's call. First a sender from a public (TEST-NET) address, which the board's
# default does not hear; then the desktop's private address, exactly as the README writes it.
start_board "$tmp/board.log" --model "$tmp/face.aamq" --input stream:9100 -o "$tmp/call.y4m"
grep -q "avatar stream on 0.0.0.0:9100 .*senders allowed: local" "$tmp/board.log" ||
  fail "the board does not listen on all its addresses with senders from local: $(cat "$tmp/board.log")"
in_a "$track" "$tmp/face.aam" --input "$tmp/clip.y4m" --stream 198.51.100.2:9100 2>"$tmp/public.log" ||
  { cat "$tmp/public.log" >&2; fail "aam-track --stream to the TEST-NET address failed"; }
read -r public_frames public_packets <<<"$(sent_of "$tmp/public.log")"
sleep 0.5
in_a "$track" "$tmp/face.aam" --input "$tmp/clip.y4m" --stream "$board:9100" 2>"$tmp/desktop.log" ||
  { cat "$tmp/desktop.log" >&2; fail "aam-track --stream $board:9100 failed"; }
read -r sent_frames sent_packets <<<"$(sent_of "$tmp/desktop.log")"
sleep 1  # the last frames play out of the player's queue
stop_board "$tmp/board.log"
received=$(received_of "$tmp/board.log")
echo "two machines: $sent_frames frames in $sent_packets packets sent from $desktop to $board:9100;" \
     "received/lost/refused: $received"
[ "$received" = "$sent_frames 0 0" ] ||
  { cat "$tmp/board.log" >&2; fail "the call between the namespaces lost frames: sent $sent_frames, got $received"; }
grep -q "packet from 198.51.100.1:[0-9]* ignored: not an allowed sender (--stream-allow local" "$tmp/board.log" ||
  { cat "$tmp/board.log" >&2; fail "the TEST-NET sender was not named as not allowed"; }
grep -q "avatar stream: $public_packets packets from senders not allowed ignored (--stream-allow local)" "$tmp/board.log" ||
  { cat "$tmp/board.log" >&2; fail "not all $public_packets packets of the TEST-NET sender ($public_frames frames) were ignored"; }

# Every frame written is one the stream carried (or the mean face before it), and the face moved.
frame_md5s "$tmp/call.y4m" >"$tmp/call.md5"
shown=$(wc -l <"$tmp/call.md5")
mean=$(head -1 "$tmp/call.md5")
grep -qxF "$mean" "$tmp/ref.md5" && fail "the board's first frame is a stream frame: it cannot have been the mean face"
foreign=$(grep -vxF "$mean" "$tmp/call.md5" | grep -cvxFf "$tmp/ref.md5" || true)
from_stream=$(grep -cxFf "$tmp/ref.md5" "$tmp/call.md5" || true)
distinct=$(grep -xFf "$tmp/ref.md5" "$tmp/call.md5" | sort -u | wc -l)
echo "two machines: the board wrote $shown frames, $from_stream of them the stream's ($distinct distinct)," \
     "$foreign neither the stream's nor the mean face"
[ "$foreign" -eq 0 ] || fail "$foreign frames written by the board are not frames of the stream"
[ "$distinct" -ge 15 ] || fail "the face did not move through the stream: $distinct distinct frames"

# 2. Widened: the same TEST-NET sender is heard once the board names its network.
start_board "$tmp/wide.log" --model "$tmp/face.aamq" --input stream:9100 --stream-allow local,198.51.100.0/24 \
  -o "$tmp/wide.y4m"
in_a "$track" "$tmp/face.aam" --input "$tmp/clip.y4m" --stream 198.51.100.2:9100 2>"$tmp/public2.log" ||
  { cat "$tmp/public2.log" >&2; fail "aam-track --stream to the TEST-NET address failed"; }
read -r wide_frames _ <<<"$(sent_of "$tmp/public2.log")"
sleep 1
stop_board "$tmp/wide.log"
[ "$(received_of "$tmp/wide.log")" = "$wide_frames 0 0" ] ||
  { cat "$tmp/wide.log" >&2; fail "--stream-allow 198.51.100.0/24 did not hear the TEST-NET sender"; }
grep -q "not an allowed sender" "$tmp/wide.log" && fail "a widened board still refused a sender"
echo "two machines: with --stream-allow local,198.51.100.0/24 the TEST-NET sender's $wide_frames frames arrived"

# 3. OSC: on loopback by default, so the desktop's packets never reach the player; with
# --osc-bind 0.0.0.0 the TEST-NET sender is refused (the face does not move) and the private one
# moves the face.
osc_distinct() { frame_md5s "$1" | sort -u | wc -l; }
osc_run() {  # NAME SENDER_TARGET FPS TIMEOUT PLAYER_ARGS...
  local name=$1 target=$2 fps=$3 timeout=$4; shift 4
  start_board "$tmp/$name.log" --model "$tmp/face.aamq" --input osc "$@" --size 64x64 --timeout "$timeout" \
    -o "$tmp/$name.y4m"
  in_a "$track" "$tmp/face.aam" --input "$tmp/clip.y4m" --fps "$fps" --osc "$target" 2>"$tmp/$name-send.log" ||
    { cat "$tmp/$name-send.log" >&2; fail "aam-track --osc $target failed"; }
  kill -0 "$player" 2>"$tmp/kill.err" || fail "aam-play ($name) ended before the sender did: the test proves nothing"
  wait "$player" || { cat "$tmp/$name.log" >&2; fail "aam-play --input osc $* failed"; }
}
osc_run osc-default "$board:9000" 50 4
[ "$(osc_distinct "$tmp/osc-default.y4m")" -eq 1 ] ||
  fail "OSC bound to loopback by default still took the desktop's packets"
osc_run osc-public 198.51.100.2:9000 50 4 --osc-bind 0.0.0.0
grep -q "OSC: OSC packet from a sender not allowed (198.51.100.1; --osc-allow local)" "$tmp/osc-public.log" ||
  { cat "$tmp/osc-public.log" >&2; fail "the TEST-NET OSC sender was not refused"; }
[ "$(osc_distinct "$tmp/osc-public.y4m")" -eq 1 ] || fail "the TEST-NET OSC sender moved the face"
osc_run osc-desktop "$board:9000" 25 6 --osc-bind 0.0.0.0
grep -q "not allowed" "$tmp/osc-desktop.log" && fail "the desktop's OSC was refused: $(cat "$tmp/osc-desktop.log")"
moved=$(osc_distinct "$tmp/osc-desktop.y4m")
echo "two machines: OSC on loopback took nothing from the desktop; on 0.0.0.0 the TEST-NET sender was refused" \
     "and the desktop's moved the face ($moved distinct frames)"
[ "$moved" -gt 20 ] || fail "OSC from the desktop did not move the face ($moved distinct frames)"
