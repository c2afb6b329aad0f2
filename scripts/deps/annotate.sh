#!/usr/bin/env bash
# The annotator's browser test: installs the pinned playwright-core (tests/browser/
# package-lock.json) into tests/browser/node_modules with `npm ci`, unless that exact version
# is already there. Never downloads a browser: the test drives Debian's /usr/bin/chromium.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
cd "$root/tests/browser"
if ! command -v node >/dev/null || ! command -v npm >/dev/null; then
  echo "annotate.sh: node and npm are needed for the browser test (Node.js >= 20)" >&2
  exit 1
fi
major=$(node -p 'process.versions.node.split(".")[0]')
if [ "$major" -lt 20 ]; then
  echo "annotate.sh: playwright-core needs Node.js >= 20, found $(node --version)" >&2
  exit 1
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
