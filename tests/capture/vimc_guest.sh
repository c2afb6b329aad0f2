#!/bin/sh
# Runs inside the qemu guest (busybox sh) after vimc, the kernel's virtual media-controller
# camera, is loaded (scripts/ci/41-capture-libcamera-qemu.sh): aam-capture and aam-track through
# libcamera 0.0.3's vimc pipeline handler, as on a board whose camera only libcamera reaches.
# Each check prints "CHECK ok ..." or "CHECK FAIL ..."; the host counts them.
fails=0
check() {  # description, then a command that must succeed
  what=$1
  shift
  if "$@"; then echo "CHECK ok $what"; else echo "CHECK FAIL $what"; fails=$((fails + 1)); fi
}
# Runs aam-capture (or aam-track) with its messages in /tmp/out.log, shown without colours.
run() {  # program args...
  "$@" > /tmp/out.log 2>&1
  status=$?
  sed 's/\x1b\[[0-9;]*m//g' /tmp/out.log | tail -n 8
  echo "-- exit status $status"
  return $status
}
png_size() {  # PNG width and height from the IHDR chunk (big-endian, bytes 16..23)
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
  tail -n +2 "$1/manifest.csv" | cut -d, -f2 | awk 'NR > 1 && $1 <= prev {exit 1} {prev = $1}'
}
logged() { grep -q "$1" /tmp/out.log; }

# vimc's sensor draws 75% colour bars (its test pattern 0); the debayer and scaler keep them.
# Below its 16th row it writes text over them (colour order, controls, size, a stream clock:
# vimc-sensor.c), which the scaler's factor 3 puts below row 48 of a 318x240 frame.
# Reads the 8 bars' centres on rows 10 and 40 of frame INDEX of a 318x240 recording of FOURCC
# (RGB3: bytes R, G, B; BGR3: B, G, R) and compares them with white, yellow, cyan, green,
# magenta, red, blue and black (191 or 0 a channel, within 24 levels).
bars_ok() {  # recording fourcc index
  frame_bytes=$((954 * 240))
  base=$((32 + $3 * (24 + frame_bytes) + 24))  # header, then 24-byte records before each payload
  for y in 10 40; do
    line=""
    for i in 0 1 2 3 4 5 6 7; do
      x=$(((2 * i + 1) * 318 / 16))
      line="$line $(od -A n -t u1 -j $((base + y * 954 + 3 * x)) -N 3 "$1")"
    done
    echo "  frame $3 row $y: $line"
    echo "$line" | awk -v order="$2" '{
      split("1 1 1  1 1 0  0 1 1  0 1 0  1 0 1  1 0 0  0 0 1  0 0 0", want, " ")
      for (i = 0; i < 8; i++) {
        r = want[3 * i + 1] * 191; g = want[3 * i + 2] * 191; b = want[3 * i + 3] * 191
        if (order == "BGR3") { t = r; r = b; b = t }
        d1 = $(3 * i + 1) - r; d2 = $(3 * i + 2) - g; d3 = $(3 * i + 3) - b
        if (d1 < -24 || d1 > 24 || d2 < -24 || d2 > 24 || d3 < -24 || d3 > 24) exit 1
      }
    }' || return 1
  done
}

# libcamera 0.0.3 lists only devices udev has initialised and hears of unplugging from udev's
# events, so Debian's own systemd-udevd runs here as it does on a board (no rules needed).
mkdir -p /run
mount -t tmpfs run /run
/lib/systemd/systemd-udevd --daemon
udevadm trigger --action=add
udevadm settle --timeout=30

echo "== the media-controller topology vimc registered"
for n in /sys/class/video4linux/*/name; do printf '%s: %s\n' "$(basename "$(dirname "$n")")" "$(cat "$n")"; done
check "vimc registered its sensors, debayers, scaler and capture nodes" sh -c '
  names=$(cat /sys/class/video4linux/*/name)
  for e in "Sensor A" "Sensor B" "Debayer A" "Debayer B" "Scaler" "Raw Capture 0" "Raw Capture 1" "RGB/YUV Input" "RGB/YUV Capture"; do
    echo "$names" | grep -qx "$e" || { echo "  no entity $e"; exit 1; }
  done'
ls /dev/media0 > /tmp/out.log 2>&1
check "the media device node exists" logged /dev/media0

# vimc's capture node straight through V4L2, before libcamera has configured the pipeline:
# the formats vimc sets at load do not agree along its links, so STREAMON fails (EPIPE);
# aam-capture names that and the way out.
echo "== V4L2: /dev/video2 (RGB/YUV Capture) before the pipeline is configured"
run aam-capture --device /dev/video2 --format rgb24 --width 318 --height 240 --count 3 --out /tmp/v4l2
check "V4L2 capture fails" [ "$status" -eq 1 ]
check "the error says the media pipeline's formats do not match" logged "VIDIOC_STREAMON failed: Broken pipe (the formats along its media pipeline do not match this node's 318x240 RGB3"

echo "== aam-capture --list"
run aam-capture --list
check "--list names the libcamera camera" logged "^libcamera camera 0: platform/vimc.0 Sensor B"

echo "== 10 frames of 318x240 RGB24, recorded"
run aam-capture --camera 0 --format rgb24 --width 318 --height 240 --count 10 --out /tmp/rgb --record /tmp/rgb.aamrec
check "capture exits 0" [ "$status" -eq 0 ]
check "a size and format vimc has are not adjusted" sh -c '! grep -q adjusted /tmp/out.log'
echo "-- manifest /tmp/rgb"
cat /tmp/rgb/manifest.csv
check "10 RGB3 frames of 318x240" manifest_ok /tmp/rgb 10 RGB3 318 240
check "the first frame is vimc's colour bars in R, G, B order" bars_ok /tmp/rgb.aamrec RGB3 0
check "the last frame is vimc's colour bars" bars_ok /tmp/rgb.aamrec RGB3 9

# libcamera left the pipeline set for 318x240 BGR888 (V4L2's RGB24): the node now streams.
echo "== V4L2: /dev/video2 after libcamera configured the pipeline"
run aam-capture --device /dev/video2 --format rgb24 --width 318 --height 240 --count 3 --out /tmp/v4l2 --record /tmp/v4l2.aamrec
check "V4L2 capture exits 0" [ "$status" -eq 0 ]
check "3 RGB3 frames of 318x240 through V4L2" manifest_ok /tmp/v4l2 3 RGB3 318 240
check "they are the colour bars" bars_ok /tmp/v4l2.aamrec RGB3 0

echo "== replay of that recording"
run aam-capture --replay /tmp/rgb.aamrec --out /tmp/replay
check "replay exits 0" [ "$status" -eq 0 ]
check "replay gives the recorded frames" manifest_ok /tmp/replay 10 RGB3 318 240
check "replayed PNGs equal the captured PNGs" sh -c 'n=0; for f in $(tail -n +2 /tmp/rgb/manifest.csv | cut -d, -f1); do
  cmp -s /tmp/rgb/$f /tmp/replay/$f || exit 1; n=$((n + 1)); done; [ $n -eq 10 ]'

echo "== BGR24 (libcamera's RGB888)"
run aam-capture --camera 0 --format bgr24 --width 318 --height 240 --count 2 --out /tmp/bgr --record /tmp/bgr.aamrec
check "capture exits 0" [ "$status" -eq 0 ]
check "2 BGR3 frames of 318x240" manifest_ok /tmp/bgr 2 BGR3 318 240
check "the frame is the colour bars in B, G, R order" bars_ok /tmp/bgr.aamrec BGR3 0
# (Its PNG cannot be compared with the RGB24 capture's: the sensor's text includes a clock
# since the stream started. capture_unit_test checks that both byte orders convert alike.)

echo "== a size the camera adjusts"
run aam-capture --camera 0 --width 320 --height 241 --count 3 --out /tmp/adjusted
check "capture exits 0" [ "$status" -eq 0 ]
check "the adjustment is a warning naming both sizes" logged "warning: .*camera adjusted 320x241-BGR888 to 318x240-BGR888"
check "3 frames of the adjusted size" manifest_ok /tmp/adjusted 3 RGB3 318 240

echo "== a format vimc does not have"
run aam-capture --camera 0 --format yuyv --width 318 --height 240 --count 2 --out /tmp/yuyv
check "capture exits 0" [ "$status" -eq 0 ]
check "the warning says YUYV became BGR888" logged "camera adjusted 318x240-YUYV to 318x240-BGR888"
check "2 RGB3 frames" manifest_ok /tmp/yuyv 2 RGB3 318 240

echo "== the default configuration"
# 1920x1080 frames come slowly from the emulated machine's software pipeline: a longer --timeout.
run aam-capture --camera 0 --count 2 --timeout 20000 --out /tmp/default
check "capture exits 0" [ "$status" -eq 0 ]
check "2 frames of libcamera's vimc default, 1920x1080 BGR888" manifest_ok /tmp/default 2 RGB3 1920 1080

echo "== --still"
run aam-capture --camera 0 --still --width 318 --height 240 --count 3 --out /tmp/still
check "still capture exits 0" [ "$status" -eq 0 ]
check "3 still frames of 318x240" manifest_ok /tmp/still 3 RGB3 318 240

echo "== --fps"
run aam-capture --camera 0 --fps 10 --width 318 --height 240 --count 3 --out /tmp/fps
check "capture with --fps exits 0" [ "$status" -eq 0 ]
check "the warning says vimc has no frame duration control" logged "the camera has no frame duration control; --fps is ignored"
check "3 frames" manifest_ok /tmp/fps 3 RGB3 318 240

echo "== no such camera"
run aam-capture --camera 1 --count 1 --out /tmp/none
check "--camera 1 fails, naming the count" sh -c '[ '"$status"' -eq 1 ] && grep -q "no camera .1. (1 found" /tmp/out.log'

echo "== aam-track on the camera (a test pattern has no face)"
run aam-track /test/model.aam --camera 0 --frames 3
check "aam-track exits 0" [ "$status" -eq 0 ]
check "every frame lost and reported" logged "^aam-track: 3 frames from libcamera camera platform/vimc.0 Sensor B: 0 tracked, 3 lost"

# (A udev "remove" event alone does not stop a vimc camera: libcamera 0.0.3 logs "Media device
# for node /dev/media0 removed." but only its UVC pipeline handler turns that into the camera's
# disconnected signal. Unbinding the driver is what a pulled cable does.)
echo "== the camera unbound while streaming"
aam-capture --camera 0 --width 318 --height 240 --count 150 --out /tmp/gone --record /tmp/gone.aamrec > /tmp/gone.log 2>&1 &
pid=$!
n=0
while [ "$(tail -n +2 /tmp/gone/manifest.csv 2> /tmp/ignored | wc -l)" -lt 5 ] && [ $n -lt 300 ]; do sleep 0.1; n=$((n + 1)); done
echo vimc.0 > /sys/bus/platform/drivers/vimc/unbind
wait $pid
status=$?
sed 's/\x1b\[[0-9;]*m//g' /tmp/gone.log | grep -v ' ERROR ' | tail -n 4
check "capture exits 1" [ "$status" -eq 1 ]
check "the message says the camera vanished" grep -q "error: libcamera camera platform/vimc.0 Sensor B: camera vanished while streaming (.*) after [0-9]* frames" /tmp/gone.log
saved=$(tail -n +2 /tmp/gone/manifest.csv | wc -l)
echo "  $saved frames saved"
check "the saved frames are kept (at least the 5 before the unbind)" manifest_ok /tmp/gone "$saved" RGB3 318 240
check "the manifest lists every PNG there" [ "$(ls /tmp/gone/*.png | wc -l)" -eq "$saved" ]
check "the summary counts them" grep -q "saved $saved frames" /tmp/gone.log
check "at least 5 saved" [ "$saved" -ge 5 ]
run aam-capture --replay /tmp/gone.aamrec --out /tmp/gone-replay
check "the recording is finished and replays the same frames" manifest_ok /tmp/gone-replay "$saved" RGB3 318 240

echo "AAM-QEMU-CHECKS failed=$fails"
[ "$fails" -eq 0 ]
