#!/usr/bin/env bash
# Downloads Debian's own kernel package for ARCH (amd64 or arm64) with `apt-get download` and
# unpacks it (never installs it) into OUTDIR/root. Prints the kernel release, e.g. 6.1.0-58-amd64.
#   tests/qemu/fetch-kernel.sh amd64 /tmp/k [MODULE_DIR...]
#     ->  /tmp/k/root/boot/vmlinuz-*, /tmp/k/root/lib/modules/*/{modules.*,kernel/...}
# MODULE_DIRs (e.g. drivers/media) limit what is unpacked under kernel/ (all of it by default,
# about 400 MB); the dependencies of the modules you load must lie inside them.
# OUTDIR may be a cache kept between runs: when it already holds the kernel apt names now
# (unpacked with the same MODULE_DIRs), nothing is downloaded.
# A foreign ARCH uses a private apt state (OUTDIR/apt, or $AAM_QEMU_APT_DIR) so the host's dpkg
# is untouched.
set -euo pipefail
arch=${1:?usage: fetch-kernel.sh amd64|arm64 OUTDIR}
out=${2:?usage: fetch-kernel.sh amd64|arm64 OUTDIR}
shift 2
patterns=('./boot/vmlinu*' './lib/modules/*/modules.*')
if [ $# -eq 0 ]; then
  patterns+=('./lib/modules/*/kernel/*')
else
  for dir in "$@"; do patterns+=("./lib/modules/*/kernel/$dir/*"); done
fi
mkdir -p "$out"
out=$(cd "$out" && pwd)

here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
# shellcheck source=tests/qemu/foreign-apt.sh
source "$here/foreign-apt.sh"
foreign_apt_setup "$arch" "${AAM_QEMU_APT_DIR:-$out/apt}"
apt_opts=("${foreign_apt_opts[@]}")

meta=linux-image-$arch
pkg=$(apt-cache "${apt_opts[@]}" depends "$meta" 2>/dev/null | awk '/Depends: linux-image-[0-9]/ {print $2; exit}')
if [ -z "$pkg" ]; then
  [ ${#apt_opts[@]} -eq 0 ] && apt-get update -qq >&2
  pkg=$(apt-cache "${apt_opts[@]}" depends "$meta" | awk '/Depends: linux-image-[0-9]/ {print $2; exit}')
fi
[ -n "$pkg" ] || { echo "fetch-kernel: cannot find the package behind $meta" >&2; exit 1; }
pkg=${pkg%%:*}
# A folder kept between runs (a cache) that already holds this very package, unpacked with the
# same module folders, is used as it is: apt names the package first, so a newer kernel in the
# archive is still fetched.
version=$(apt-cache "${apt_opts[@]}" show "$pkg:$arch" 2>/dev/null | awk '/^Version:/ {print $2; exit}')
stamp="$pkg $version ${patterns[*]}"
if [ -f "$out/root/.fetched" ] && [ "$(cat "$out/root/.fetched")" = "$stamp" ]; then
  echo "fetch-kernel: $pkg $version already unpacked in $out" >&2
  ls "$out/root/lib/modules"
  exit 0
fi
# _apt cannot write into root-owned temporary folders; download in a folder it may use.
chmod 0777 "$out"
(cd "$out" && apt-get "${apt_opts[@]}" download -qq "$pkg:$arch" >&2 2> >(grep -v 'unsandboxed' >&2))
deb=$(ls "$out"/"$pkg"_*.deb | head -n 1)
rm -rf "$out/root"
mkdir -p "$out/root"
dpkg-deb --fsys-tarfile "$deb" | tar -x -C "$out/root" --wildcards "${patterns[@]}"
rm -f "$deb"
echo "$stamp" > "$out/root/.fetched"
ls "$out/root/lib/modules"
