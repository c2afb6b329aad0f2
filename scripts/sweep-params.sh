#!/usr/bin/env bash
# Prints N lines of c for MODEL.aamq, an aam-play params file: line i sets mode (i mod modes) to
# ((i mod 7) - 3) * 20 (the runtime clamps to 3 sd) and every other mode to 0. The mode count is
# the header's u32 at byte 44 (docs/aamq-format.md). Used by the valgrind CI stage and
# scripts/board-instructions.sh, so both time the same sweep.
#   scripts/sweep-params.sh MODEL.aamq N > c.txt
set -euo pipefail
model=${1:?usage: sweep-params.sh MODEL.aamq N}
frames=${2:?usage: sweep-params.sh MODEL.aamq N}
modes=$(od -An -t u4 -j 44 -N 4 "$model" | tr -d ' ')
awk -v n="$frames" -v m="$modes" 'BEGIN { for (i = 0; i < n; i++) { line = "";
    for (j = 0; j < m; j++) line = line (j ? " " : "") ((j == i % m) ? ((i % 7) - 3) * 20 : 0);
    print line } }'
