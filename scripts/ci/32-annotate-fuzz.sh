#!/usr/bin/env bash
# libFuzzer (clang, ASan+UBSan) on what the annotator reads from outside: points request bodies,
# fit requests and template files (tests/annotate/fuzz_annotate.cpp), from the committed seeds, for a bounded time.
set -euo pipefail
root=$1
seconds=${AAM_FUZZ_SECONDS:-8}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
clang++ -std=c++20 -O1 -g -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined \
  -I"$root/model" -I"$root/tools/annotate" -I"$root/runtime/include" -I"$root/output" -I/usr/include/eigen3 -I/usr/include/opencv4 \
  -o "$work/fuzz_annotate" "$root/tests/annotate/fuzz_annotate.cpp" \
  "$root"/tools/annotate/{points_json,landmark_template,builtin_templates}.cpp \
  "$root"/model/{error,file_io,landmarks,aam_model,frame_limits}.cpp "$root/output/output_file.cpp" \
  "$root/runtime/src/crc32.cpp" -lopencv_core
cp -r "$root/tests/annotate/fuzz_seeds" "$work/corpus"
cd "$work"
echo "fuzzing fuzz_annotate for $seconds s"
./fuzz_annotate -max_total_time="$seconds" -max_len=4096 -artifact_prefix="$work/crash-" \
  corpus/points corpus/template corpus/fit 2>&1 | grep -E "^Done |ERROR|SUMMARY" || true
if ls "$work"/crash-* >/dev/null 2>&1; then
  echo "fuzz_annotate found a failing input:"; ls "$work"/crash-*; exit 1
fi
