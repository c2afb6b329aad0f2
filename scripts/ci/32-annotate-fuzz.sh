#!/usr/bin/env bash
# libFuzzer (clang, ASan+UBSan) on what the annotator reads from outside: points request bodies,
# fit requests and template files (tests/annotate/fuzz_annotate.cpp), from the committed seeds, for a bounded time.
# The target comes from the fuzz stages' shared build (tests/fuzz/build.sh).
set -euo pipefail
root=$1
seconds=${AAM_FUZZ_SECONDS:-8}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
bin=$(bash "$root/tests/fuzz/build.sh" "$root" fuzz_annotate)
cp -r "$root/tests/annotate/fuzz_seeds" "$work/corpus"
cd "$work"
echo "fuzzing fuzz_annotate for $seconds s"
"$bin/fuzz_annotate" -max_total_time="$seconds" -max_len=4096 -artifact_prefix="$work/crash-" \
  corpus/points corpus/template corpus/fit 2>&1 | grep -E "^Done |ERROR|SUMMARY" || true
if ls "$work"/crash-* >/dev/null 2>&1; then
  echo "fuzz_annotate found a failing input:"; ls "$work"/crash-*; exit 1
fi
