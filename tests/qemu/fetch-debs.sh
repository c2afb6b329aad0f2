#!/usr/bin/env bash
# Downloads Debian packages of ARCH with `apt-get download` (no dependency resolution: name
# every package) and unpacks them into OUTDIR/root, a sysroot for cross builds and for
# bundling libraries into a guest. Makes the blas/lapack links that update-alternatives would.
#   tests/qemu/fetch-debs.sh arm64 /tmp/sysroot libopencv-core-dev libopencv-core406 ...
# With --with-depends first, apt resolves the packages' dependencies (against an empty status:
# everything down to the base system) and all of them are fetched, except the C and C++
# runtime that Debian's cross toolchain (g++-aarch64-linux-gnu, ...) brings in /usr/TRIPLET:
#   tests/qemu/fetch-debs.sh --with-depends arm64 /tmp/sysroot libopencv-imgcodecs-dev liblo-dev
set -euo pipefail
with_depends=0
if [ "${1:-}" = --with-depends ]; then
  with_depends=1
  shift
fi
arch=${1:?usage: fetch-debs.sh [--with-depends] ARCH OUTDIR PACKAGE...}
out=${2:?usage: fetch-debs.sh [--with-depends] ARCH OUTDIR PACKAGE...}
shift 2
mkdir -p "$out/debs"
out=$(cd "$out" && pwd)
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
# shellcheck source=tests/qemu/foreign-apt.sh
source "$here/foreign-apt.sh"
foreign_apt_setup "$arch" "${AAM_QEMU_APT_DIR:-$out/apt}"
chmod 0777 "$out/debs"
specs=()
for pkg in "$@"; do specs+=("$pkg:$arch"); done
if [ "$with_depends" = 1 ]; then
  toolchain_runtime='^(libc6|libc6-dev|libc-dev-bin|libgcc-s1|libstdc\+\+6|gcc-[0-9]+-base|linux-libc-dev)$'
  mapfile -t names < <(apt-get "${foreign_apt_opts[@]}" -s install --no-install-recommends "${specs[@]}" 2>/dev/null |
    awk '$1 == "Inst" {print $2}' | grep -Ev "$toolchain_runtime")
  [ "${#names[@]}" -gt 0 ] || { echo "fetch-debs: apt resolved no packages for $*" >&2; exit 1; }
  specs=()
  for pkg in "${names[@]}"; do specs+=("${pkg%%:*}:$arch"); done
  set -- "${names[@]}"
fi
(cd "$out/debs" && apt-get "${foreign_apt_opts[@]}" download -qq "${specs[@]}" 2> >(grep -v unsandboxed >&2))
mkdir -p "$out/root"
for deb in "$out"/debs/*.deb; do
  dpkg-deb -x "$deb" "$out/root"
done
rm -rf "$out/debs"
case "$arch" in  # Debian's multiarch folder names (dpkg-architecture is in dpkg-dev, not always there)
  amd64) triplet=x86_64-linux-gnu ;;
  arm64) triplet=aarch64-linux-gnu ;;
  armhf) triplet=arm-linux-gnueabihf ;;
  *) triplet=$(dpkg-architecture -a "$arch" -qDEB_HOST_MULTIARCH) ;;
esac
for lib in blas/libblas.so.3 lapack/liblapack.so.3 blas/libblas.so lapack/liblapack.so; do
  target="$out/root/usr/lib/$triplet/$lib"
  if [ -e "$target" ]; then
    ln -sfn "$lib" "$out/root/usr/lib/$triplet/$(basename "$lib")"
  fi
done
echo "fetch-debs: $# packages of $arch in $out/root" >&2
