# Sourced by fetch-kernel.sh and fetch-debs.sh: apt options for a private apt state of a
# foreign architecture in DIR (same sources as the host, own lists and cache), so packages of
# another architecture can be downloaded without `dpkg --add-architecture` touching the host.
#   foreign_apt_setup ARCH DIR   -> sets the array foreign_apt_opts (empty for the host's arch)
foreign_apt_setup() {
  local arch=$1 dir=$2
  foreign_apt_opts=()
  [ "$arch" = "$(dpkg --print-architecture)" ] && return 0
  mkdir -p "$dir/lists/partial" "$dir/cache/archives/partial" "$dir/status"
  [ -e "$dir/status/status" ] || : > "$dir/status/status"
  foreign_apt_opts=(-o "APT::Architecture=$arch" -o "APT::Architectures::=$arch"
                    -o "Dir::State::Lists=$dir/lists" -o "Dir::State::status=$dir/status/status"
                    -o "Dir::Cache=$dir/cache" -o "Debug::NoLocking=1")
  if ! ls "$dir/lists/"*Packages* > /dev/null 2>&1; then
    apt-get "${foreign_apt_opts[@]}" update -qq >&2
  fi
}
