#!/usr/bin/env bash
# Downloads Debian packages of ARCH with `apt-get download` (no dependency resolution: name
# every package) and unpacks them into OUTDIR/root, a sysroot for cross builds and for
# bundling libraries into a guest. Makes the blas/lapack links that update-alternatives would.
#   tests/qemu/fetch-debs.sh arm64 /tmp/sysroot libopencv-core-dev libopencv-core406 ...
set -euo pipefail
arch=${1:?usage: fetch-debs.sh ARCH OUTDIR PACKAGE...}
out=${2:?usage: fetch-debs.sh ARCH OUTDIR PACKAGE...}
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
