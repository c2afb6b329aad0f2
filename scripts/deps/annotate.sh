#!/usr/bin/env bash
# The annotator's browser test: installs the pinned playwright-core (tests/browser/
# package-lock.json) into tests/browser/node_modules with `npm ci`, unless that exact version
# is already there. Never downloads a browser: the test drives Debian's /usr/bin/chromium.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
cd "$root/tests/browser"
if ! command -v node >/dev/null || ! command -v npm >/dev/null; then
  # A fresh Debian 12 has no Node.js: take Debian's (18). The machine may have a newer one.
  sudo=""
  [ "$(id -u)" -eq 0 ] || sudo="sudo"
  echo "annotate.sh: installing Debian's nodejs and npm for the browser test"
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends nodejs npm
fi
major=$(node -p 'process.versions.node.split(".")[0]')
# playwright-core is pinned to 1.61.0, the last release that runs on Debian 12's Node.js 18.
if [ "$major" -lt 18 ]; then
  # The browser test then reports itself skipped (outside CI); every other test still runs.
  echo "annotate.sh: note: playwright-core needs Node.js >= 18, found $(node --version);" \
       "the annotator's browser test will be skipped" >&2
  exit 0
fi
wanted=$(node -p 'require("./package-lock.json").packages["node_modules/playwright-core"].version')
have=$(node -p 'try { require("./node_modules/playwright-core/package.json").version } catch { "" }')
if [ "$have" = "$wanted" ]; then
  echo "annotate.sh: playwright-core $have present"
  exit 0
fi
# Playwright must not fetch browsers of its own; there is no network for that here.
PLAYWRIGHT_SKIP_BROWSER_DOWNLOAD=1 npm ci --no-audit --no-fund --loglevel=error
echo "annotate.sh: installed playwright-core $wanted"
