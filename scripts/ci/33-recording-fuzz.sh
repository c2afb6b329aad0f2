#!/usr/bin/env bash
# libFuzzer (clang, ASan+UBSan) on the capture recording reader and the pixel converters behind
# it, with every frame's payload CRC repaired by the harness (tests/fuzz/fuzz_recording_repaired.cpp)
# so that mutations reach past the checksum. Seeds: the committed recordings. Bounded time.
set -euo pipefail
root=$1
seconds=${AAM_FUZZ_SECONDS:-8}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
c=$root/capture
clang++ -std=c++20 -O1 -g -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined \
  -I"$c" -I"$root/output" -I/usr/include/opencv4 -o "$work/fuzz_recording_repaired" \
  "$root/tests/fuzz/fuzz_recording_repaired.cpp" "$root/output/output_file.cpp" \
  "$c"/{status,pixel_format,recording,file_write,log,convert}.cpp -lz -lopencv_core -lopencv_imgproc
mkdir -p "$work/corpus"
cp "$root"/tests/capture/fixtures/*.aamrec "$work/corpus/"
echo "fuzzing recordings (CRCs repaired) for $seconds s"
ASAN_OPTIONS=detect_leaks=1 "$work/fuzz_recording_repaired" -max_total_time="$seconds" -max_len=200000 \
  -print_final_stats=1 -artifact_prefix="$work/crash-" "$work/corpus" 2>&1 | grep -E "^Done |DONE|ERROR|SUMMARY" || true
if ls "$work"/crash-* >/dev/null 2>&1; then
  echo "the recording fuzzer found a failing input:"; ls "$work"/crash-*; exit 1
fi

# The Y4M reader (capture/y4m_source.cpp) and the planar converters, seeded with ffmpeg's streams.
clang++ -std=c++20 -O1 -g -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined \
  -I"$c" -I"$root/output" -I/usr/include/opencv4 -o "$work/fuzz_y4m" \
  "$c/fuzz/fuzz_y4m.cpp" "$c"/{status,pixel_format,y4m_source,replay_source,log,convert,recording,file_write}.cpp \
  "$root/output/output_file.cpp" -lz -lopencv_core -lopencv_imgproc
mkdir -p "$work/y4m-corpus"
cp "$root"/tests/capture/fixtures/y4m/*.y4m "$work/y4m-corpus/"
echo "fuzzing the Y4M reader for $seconds s"
ASAN_OPTIONS=detect_leaks=1 "$work/fuzz_y4m" -max_total_time="$seconds" -max_len=20000 -rss_limit_mb=2560 \
  -print_final_stats=1 -artifact_prefix="$work/y4m-crash-" "$work/y4m-corpus" 2>&1 | grep -E "^Done |DONE|ERROR|SUMMARY" || true
if ls "$work"/y4m-crash-* >/dev/null 2>&1; then
  echo "the Y4M fuzzer found a failing input:"; ls "$work"/y4m-crash-*; exit 1
fi
