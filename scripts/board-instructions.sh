#!/usr/bin/env bash
# Instructions a frame of the board's build executes: aam-play cross-built for aarch64 and armhf
# (by scripts/ci/20-runtime-cross.sh, in build-aarch64/ and build-armhf/) run under qemu-user
# with a tiny instruction-counting plugin (tests/qemu/insn_count.c); (count for 101 frames -
# count for 1 frame) / 100 is the cost of one frame, parsing and writing included.
#   scripts/board-instructions.sh [MODEL.aamq] [WxH] [FORMAT]
#   HEAD="20 5 0" scripts/board-instructions.sh franck-head3d.aamq   (a HEAD_3D model turned so)
# The figures feed the Cortex-A53 estimate in docs/runtime.md. qemu proves correctness and
# counts instructions; it says nothing about the board's time per instruction.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
model=${1:-$root/tests/runtime/fixtures/cootes-colour-dense.aamq}
size=${2:-240x240}
format=${3:-rgb565}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
gcc -shared -fPIC -O2 -o "$work/insn_count.so" "$root/tests/qemu/insn_count.c"
for n in 1 101; do
  bash "$root/scripts/sweep-params.sh" "$model" "$n" | sed "${HEAD:+s/\$/ head $HEAD/}" > "$work/c$n.txt"
done
count() {  # EMULATOR SYSROOT PLAYER FRAMES
  "$1" -L "$2" -plugin "$work/insn_count.so" "$3" --model "$model" --params-file "$work/c$4.txt" --raw \
    --format "$format" --size "$size" -q -o "$work/out.raw" 2>&1 | sed -n 's/^guest instructions: //p'
}
for arch in aarch64 armhf; do
  player=$root/build-$arch/tools/aam-play
  [ -x "$player" ] || { echo "board-instructions.sh: $player missing: run scripts/ci/20-runtime-cross.sh first" >&2; exit 1; }
  emulator=qemu-aarch64 sysroot=/usr/aarch64-linux-gnu
  [ "$arch" = armhf ] && emulator=qemu-arm sysroot=/usr/arm-linux-gnueabihf
  one=$(count "$emulator" "$sysroot" "$player" 1)
  many=$(count "$emulator" "$sysroot" "$player" 101)
  echo "$arch: $(( (many - one) / 100 )) instructions a frame ($(basename "$model"), $size $format${HEAD:+, head $HEAD})"
done
