#!/usr/bin/env bash
# Builds a busybox initramfs that loads kernel modules from an unpacked Debian kernel and runs
# one test script, for tests/qemu/run-vm.sh. Reusable: vivid for capture, vfb/vkms for display.
#
#   make-initramfs.sh --kernel-root DIR --out initrd.gz --run guest.sh
#                     [--module "NAME ARGS..."]...   module and its dependencies, in load order
#                     [--module-file FILE.ko ARGS]... a module built out of tree
#                     [--bundle HOSTPATH:GUESTPATH]... a program plus the shared libraries ldd lists
#                     [--file HOSTPATH:GUESTPATH]...  plain files
#                     [--busybox PATH]                static busybox (default /bin/busybox)
#                     [--lib-path DIR:DIR...]         resolve --bundle's libraries with readelf in these
#                                                     folders instead of ldd (cross builds); they go to /lib
#                     [--no-ldd]                      --bundle copies only the program (a static binary)
#                     [--no-compress]                 a plain cpio: for big bundles (OpenCV's 190 MB of
#                                                     libraries) gzip costs more time, here and in the
#                                                     emulated guest's unpacking, than the bytes save
#
# The guest's /init (tests/qemu/init.sh) mounts proc, sys, devtmpfs and a tmpfs on /tmp,
# insmods the modules, runs /test/run.sh and prints "AAM-QEMU-EXIT <status>" before powering off.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
kroot="" out="" run="" busybox=/bin/busybox use_ldd=1 lib_path="" compress=1
modules=() module_files=() bundles=() files=()
while [ $# -gt 0 ]; do
  case "$1" in
    --kernel-root) kroot=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    --run) run=$2; shift 2 ;;
    --module) modules+=("$2"); shift 2 ;;
    --module-file) module_files+=("$2"); shift 2 ;;
    --bundle) bundles+=("$2"); shift 2 ;;
    --file) files+=("$2"); shift 2 ;;
    --busybox) busybox=$2; shift 2 ;;
    --no-ldd) use_ldd=0; shift ;;
    --no-compress) compress=0; shift ;;
    --lib-path) lib_path=$2; shift 2 ;;
    *) echo "make-initramfs: unknown argument $1" >&2; exit 2 ;;
  esac
done
[ -n "$kroot" ] && [ -n "$out" ] && [ -n "$run" ] || { echo "make-initramfs: need --kernel-root, --out and --run" >&2; exit 2; }
[ -x "$busybox" ] || { echo "make-initramfs: $busybox missing (install busybox-static)" >&2; exit 1; }
file -L "$busybox" | grep -q 'statically linked' || { echo "make-initramfs: $busybox is not static" >&2; exit 1; }

kver=$(ls "$kroot/lib/modules" | head -n 1)
stage=$(mktemp -d)
trap 'rm -rf "$stage"' EXIT
mkdir -p "$stage"/{bin,dev,proc,sys,tmp,modules,test,usr/bin,usr/local/bin}
cp "$busybox" "$stage/bin/busybox"
cp "$here/init.sh" "$stage/init"
chmod 0755 "$stage/init"
cp "$run" "$stage/test/run.sh"

# Modules: modprobe resolves the dependency order against the unpacked tree.
: > "$stage/modules/load.list"
if [ ${#modules[@]} -gt 0 ]; then
  depmod -b "$kroot" "$kver"
  for spec in "${modules[@]}"; do
    read -r name args <<< "$spec"
    paths=$(modprobe -d "$kroot" -S "$kver" --show-depends "$name" | awk '$1 == "insmod" {print $2}')
    [ -n "$paths" ] || { echo "make-initramfs: module $name not found in $kroot" >&2; exit 1; }
    last=$(echo "$paths" | tail -n 1)  # modprobe lists the module itself last
    for p in $paths; do
      base=$(basename "$p")
      base=${base%.xz}; base=${base%.zst}
      grep -q "^$base\\b" "$stage/modules/load.list" && continue
      case "$p" in
        *.xz) xz -dc "$p" > "$stage/modules/$base" ;;
        *.zst) zstd -qdc "$p" > "$stage/modules/$base" ;;
        *) cp "$p" "$stage/modules/$base" ;;
      esac
      if [ "$p" = "$last" ]; then
        echo "$base $args" >> "$stage/modules/load.list"
      else
        echo "$base" >> "$stage/modules/load.list"
      fi
    done
  done
fi
for spec in "${module_files[@]}"; do
  read -r path args <<< "$spec"
  cp "$path" "$stage/modules/"
  echo "$(basename "$path") $args" >> "$stage/modules/load.list"
done

copy_to() {  # HOSTPATH GUESTPATH
  mkdir -p "$stage/$(dirname "$2")"
  cp -L "$1" "$stage/$2"
}
find_lib() {  # NAME -> the first match in --lib-path
  local dir
  IFS=: read -r -a dirs <<< "$lib_path"
  for dir in "${dirs[@]}"; do
    [ -e "$dir/$1" ] && { echo "$dir/$1"; return 0; }
  done
  return 1
}
bundle_cross() {  # ELF file: its interpreter at its own path, its NEEDED libraries (recursively) in /lib
  local interp needed lib
  interp=$(readelf -l "$1" 2>/dev/null | sed -n 's/.*Requesting program interpreter: \(.*\)]/\1/p')
  if [ -n "$interp" ] && [ ! -e "$stage/$interp" ]; then
    lib=$(find_lib "$(basename "$interp")") || { echo "make-initramfs: interpreter $interp not in --lib-path" >&2; exit 1; }
    copy_to "$lib" "$interp"
  fi
  for needed in $(readelf -d "$1" | sed -n 's/.*(NEEDED).*\[\(.*\)\]/\1/p'); do
    [ -e "$stage/lib/$needed" ] && continue
    lib=$(find_lib "$needed") || { echo "make-initramfs: $needed (needed by $1) not in --lib-path" >&2; exit 1; }
    copy_to "$lib" "/lib/$needed"
    bundle_cross "$lib"
  done
}
for spec in "${bundles[@]}"; do
  host=${spec%%:*} guest=${spec#*:}
  copy_to "$host" "$guest"
  if [ -n "$lib_path" ]; then
    bundle_cross "$host"
  elif [ "$use_ldd" = 1 ]; then
    # Libraries at the same absolute paths as on the host, the loader included.
    ldd "$host" | awk '$2 == "=>" && $3 ~ /^\// {print $3} $1 ~ /^\// {print $1}' | sort -u | while read -r lib; do
      [ -e "$stage/$lib" ] || copy_to "$lib" "$lib"
    done
  fi
done
for spec in "${files[@]}"; do
  copy_to "${spec%%:*}" "${spec#*:}"
done

if [ "$compress" = 1 ]; then
  (cd "$stage" && find . | cpio -o -H newc --quiet) | gzip -1 > "$out"
else
  (cd "$stage" && find . | cpio -o -H newc --quiet) > "$out"
fi
echo "make-initramfs: $out ($(du -h "$out" | cut -f1)), kernel $kver, modules: $(cut -d' ' -f1 "$stage/modules/load.list" | tr '\n' ' ')" >&2
