#!/usr/bin/env bash
# Installs every Debian 12 package the project needs: the lists in scripts/deps/*.txt
# (one package a line, '#' comments), then the hooks scripts/deps/*.sh. Runs apt-get only for
# what is missing, through sudo when not root.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
mapfile -t wanted < <(cat "$here"/deps/*.txt | sed 's/#.*//' | tr -s ' \t' '\n' | sed '/^$/d' | sort -u)
missing=()
for pkg in "${wanted[@]}"; do
  dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed" || missing+=("$pkg")
done
sudo=""
[ "$(id -u)" -eq 0 ] || sudo="sudo"
if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#wanted[@]} packages present"
else
  echo "setup: installing ${missing[*]}"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
# Set-up beyond apt (e.g. pinned npm packages for the browser test): scripts/deps/*.sh.
for hook in "$here"/deps/*.sh; do
  [ -e "$hook" ] || continue
  echo "setup: $(basename "$hook")"
  bash "$hook"
done
