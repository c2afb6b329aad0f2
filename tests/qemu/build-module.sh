#!/usr/bin/env bash
# Builds a kernel module that Debian's kernel config leaves off (vimc, vkms, ...) out of tree,
# from Debian's own kernel source and against the headers of exactly the kernel the qemu tests
# boot, and caches the .ko. Everything comes from Debian's apt (`apt-get download`, unpacked,
# never installed): linux-source-<series> at the kernel package's version, linux-headers-<kver>,
# its -common part and linux-kbuild-<series>.
#
#   build-module.sh KERNEL_ROOT SOURCE_DIR CONFIG_SYMBOL CACHE_DIR   -> prints the .ko's path
#   e.g. build-module.sh /tmp/k/root drivers/media/test-drivers/vimc CONFIG_VIDEO_VIMC "$cache"
#
# KERNEL_ROOT is a tree unpacked by fetch-kernel.sh (its lib/modules/<kver> names the kernel).
# The module lands in CACHE_DIR/<name>-<kver>-<source version>.ko; a later run with the same
# kernel finds it there and builds nothing (about 40-90 s saved on 2 cores). The module's name
# is the source folder's last component, as the kernel's Makefiles in those folders name it.
set -euo pipefail
kroot=${1:?usage: build-module.sh KERNEL_ROOT SOURCE_DIR CONFIG_SYMBOL CACHE_DIR}
srcdir=${2:?usage: build-module.sh KERNEL_ROOT SOURCE_DIR CONFIG_SYMBOL CACHE_DIR}
symbol=${3:?usage: build-module.sh KERNEL_ROOT SOURCE_DIR CONFIG_SYMBOL CACHE_DIR}
cache=${4:?usage: build-module.sh KERNEL_ROOT SOURCE_DIR CONFIG_SYMBOL CACHE_DIR}
name=$(basename "$srcdir")
kver=$(ls "$kroot/lib/modules" | head -n 1)  # e.g. 6.1.0-59-amd64
series=${kver%%.0-*}                         # 6.1
arch=${kver##*-}                             # amd64
[ "$arch" = "$(dpkg --print-architecture)" ] ||
  { echo "build-module: $kver is not this machine's architecture (cross builds are not supported here)" >&2; exit 1; }
# The source at the same Debian version as the kernel image, so the module matches what the
# kernel was built from (linux-image-6.1.0-59-amd64 6.1.195-1 -> linux-source-6.1 6.1.195-1).
version=$(apt-cache show "linux-image-$kver" 2>/dev/null | awk '/^Version:/ {print $2; exit}')
[ -n "$version" ] || { echo "build-module: apt knows no linux-image-$kver (apt-get update?)" >&2; exit 1; }
mkdir -p "$cache"
ko=$cache/$name-$kver-$version.ko
if [ -f "$ko" ]; then
  echo "build-module: $name for $kver cached ($ko)" >&2
  echo "$ko"
  exit 0
fi
build_start=$(date +%s)
tmp=$(mktemp -d "$cache/$name-build.XXXXXX")
trap 'rm -rf "$tmp"' EXIT
chmod 0777 "$tmp"  # apt-get download runs as _apt
echo "build-module: building $name for $kver from linux-source-$series $version" >&2
(cd "$tmp" && apt-get download -qq "linux-source-$series=$version" "linux-headers-$kver=$version" \
   "linux-headers-${kver%-*}-common=$version" "linux-kbuild-$series=$version" 2> >(grep -v unsandboxed >&2))
mkdir -p "$tmp/root"
for deb in "$tmp"/linux-headers-*.deb "$tmp"/linux-kbuild-*.deb; do dpkg-deb -x "$deb" "$tmp/root"; done
headers=$tmp/root/usr/src/linux-headers-$kver
# The headers' Makefile includes the common part by absolute path: point it into this tree.
sed -i "s#include /usr/src/#include $tmp/root/usr/src/#" "$headers/Makefile"
# Only the module's folder out of the 140 MB source tarball.
dpkg-deb --fsys-tarfile "$tmp"/linux-source-*.deb | tar -x -C "$tmp" --wildcards "./usr/src/linux-source-$series.tar.xz"
tar -xJf "$tmp/usr/src/linux-source-$series.tar.xz" -C "$tmp" "linux-source-$series/$srcdir"
make -s -C "$headers" M="$tmp/linux-source-$series/$srcdir" "$symbol=m" modules -j"$(nproc)" \
  2>&1 | grep -v 'Skipping BTF' >&2 || true
built=$tmp/linux-source-$series/$srcdir/$name.ko
[ -f "$built" ] || { echo "build-module: the build made no $name.ko" >&2; exit 1; }
vermagic=$(modinfo -F vermagic "$built")
case "$vermagic" in
  "$kver "*) ;;
  *) echo "build-module: $name.ko has vermagic '$vermagic', not for $kver" >&2; exit 1 ;;
esac
cp "$built" "$ko.tmp"
mv "$ko.tmp" "$ko"
echo "build-module: $name for $kver built in $(( $(date +%s) - build_start )) s ($ko)" >&2
echo "$ko"
