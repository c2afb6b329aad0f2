#!/usr/bin/env bash
# Boots a kernel and initramfs under qemu (TCG, no KVM needed) with the serial console on
# stdout and in --log, and exits with the status the guest's /init printed ("AAM-QEMU-EXIT n");
# 124 when the guest never printed one (a hang past --timeout, a panic).
#   run-vm.sh --arch x86_64|aarch64 --kernel vmlinuz --initrd initrd.gz [--log FILE] [--timeout S]
#             [--memory MB] [--append "kernel args"] [-- extra qemu args]
set -euo pipefail
arch=x86_64 kernel="" initrd="" log="" timeout=240 memory=512 append=""
extra=()
while [ $# -gt 0 ]; do
  case "$1" in
    --arch) arch=$2; shift 2 ;;
    --kernel) kernel=$2; shift 2 ;;
    --initrd) initrd=$2; shift 2 ;;
    --log) log=$2; shift 2 ;;
    --timeout) timeout=$2; shift 2 ;;
    --memory) memory=$2; shift 2 ;;
    --append) append=$2; shift 2 ;;
    --) shift; extra=("$@"); break ;;
    *) echo "run-vm: unknown argument $1" >&2; exit 2 ;;
  esac
done
[ -n "$kernel" ] && [ -n "$initrd" ] || { echo "run-vm: need --kernel and --initrd" >&2; exit 2; }
[ -n "$log" ] || log=$(mktemp)
case "$arch" in
  x86_64) qemu=(qemu-system-x86_64 -machine pc -cpu max); console=ttyS0 ;;
  aarch64) qemu=(qemu-system-aarch64 -machine virt -cpu cortex-a53); console=ttyAMA0 ;;
  *) echo "run-vm: unknown arch $arch" >&2; exit 2 ;;
esac
command -v "${qemu[0]}" > /dev/null || { echo "run-vm: ${qemu[0]} missing" >&2; exit 1; }
start=$(date +%s)
set +e
timeout --foreground -k 5 "$timeout" "${qemu[@]}" -accel tcg -smp 1 -m "$memory" -nographic -no-reboot \
  -kernel "$kernel" -initrd "$initrd" -append "console=$console panic=-1 quiet loglevel=3 $append" \
  "${extra[@]}" < /dev/null 2>&1 | tr -d '\r' | tee "$log"
set -e
status=$(awk '/^AAM-QEMU-EXIT [0-9]+$/ {print $2}' "$log" | tail -n 1)
echo "run-vm: $arch guest finished in $(( $(date +%s) - start )) s with status ${status:-none}" >&2
exit "${status:-124}"
