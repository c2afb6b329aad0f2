#!/bin/sh
# Runs inside the qemu guest (busybox sh) after vivid is loaded: aam-capture against the real
# V4L2 driver in three formats, then a replay of what it recorded. Each check prints
# "CHECK ok ..." or "CHECK FAIL ..."; the manifests are printed for the host to read too.
fails=0
check() {  # description, then a command that must succeed
  what=$1
  shift
  if "$@"; then echo "CHECK ok $what"; else echo "CHECK FAIL $what"; fails=$((fails + 1)); fi
}
# PNG width and height from the IHDR chunk (big-endian, bytes 16..23).
png_size() {
  od -A n -t u1 -j 16 -N 8 "$1" | awk '{printf "%dx%d\n", $3 * 256 + $4, $7 * 256 + $8}'
}
manifest_ok() {  # dir count format width height
  rows=$(tail -n +2 "$1/manifest.csv" | wc -l)
  [ "$rows" -eq "$2" ] || { echo "  $1: $rows rows, expected $2"; return 1; }
  bad=$(tail -n +2 "$1/manifest.csv" | awk -F, -v f="$3" -v w="$4" -v h="$5" '$4 != f || $5 != w || $6 != h' | wc -l)
  [ "$bad" -eq 0 ] || { echo "  $1: $bad rows with another format or size"; return 1; }
  for png in $(tail -n +2 "$1/manifest.csv" | cut -d, -f1); do
    [ "$(png_size "$1/$png")" = "$4x$5" ] || { echo "  $1/$png is $(png_size "$1/$png")"; return 1; }
  done
  # Sequence numbers strictly increase (vivid may repeat 0 at stream start; aam-capture skips that).
  tail -n +2 "$1/manifest.csv" | cut -d, -f2 | awk 'NR > 1 && $1 <= prev {exit 1} {prev = $1}'
}

echo "== aam-capture --list"
aam-capture --list | head -n 12
check "list shows vivid" sh -c 'aam-capture --list | grep -q "driver vivid"'

for spec in "yuyv YUYV 320 180" "nv12 NV12 320 180" "grey GREY 320 180"; do
  set -- $spec
  echo "== capture $1"
  check "capture $1 exits 0" aam-capture --device /dev/video0 --format "$1" --width "$3" --height "$4" --fps 30 \
    --count 10 --out "/tmp/$1" --record "/tmp/$1.aamrec" --timeout 10000 -v
  echo "-- manifest /tmp/$1"
  cat "/tmp/$1/manifest.csv"
  check "10 $2 frames of $3x$4" manifest_ok "/tmp/$1" 10 "$2" "$3" "$4"
done

echo "== replay of the YUYV recording"
check "replay exits 0" aam-capture --replay /tmp/yuyv.aamrec --out /tmp/replay
check "replay gives the recorded frames" manifest_ok /tmp/replay 10 YUYV 320 180
check "replayed PNGs equal the captured PNGs" sh -c 'n=0; for f in $(tail -n +2 /tmp/yuyv/manifest.csv | cut -d, -f1); do cmp -s /tmp/yuyv/$f /tmp/replay/$f || exit 1; n=$((n + 1)); done; [ $n -eq 10 ]'

echo "== unknown device"
check "missing device fails" sh -c '! aam-capture --device /dev/video9 --count 1 --out /tmp/none 2> /tmp/err && grep -q "no such device" /tmp/err'

echo "AAM-QEMU-CHECKS failed=$fails"
[ "$fails" -eq 0 ]
