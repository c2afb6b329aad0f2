#!/usr/bin/env bash
# libFuzzer (clang, ASan+UBSan) on the capture recording reader and the pixel converters behind
# it, with every frame's payload CRC repaired by the harness (tests/fuzz/fuzz_recording_repaired.cpp)
# so that mutations reach past the checksum. Seeds: the committed recordings. Bounded time.
# And on the Y4M reader (capture/y4m_source.cpp) and the planar converters, seeded with ffmpeg's
# streams. The targets come from the fuzz stages' shared build (tests/fuzz/build.sh); the two run
# at the same time, one a core, each for its own time.
set -euo pipefail
root=$1
seconds=${AAM_FUZZ_SECONDS:-8}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
bin=$(bash "$root/tests/fuzz/build.sh" "$root" fuzz_recording_repaired fuzz_y4m)
mkdir -p "$work/corpus" "$work/y4m-corpus"
cp "$root"/tests/capture/fixtures/*.aamrec "$work/corpus/"
cp "$root"/tests/capture/fixtures/y4m/*.y4m "$work/y4m-corpus/"
echo "fuzzing recordings (CRCs repaired) and the Y4M reader for $seconds s each, at once"
ASAN_OPTIONS=detect_leaks=1 "$bin/fuzz_recording_repaired" -max_total_time="$seconds" -max_len=200000 \
  -print_final_stats=1 -artifact_prefix="$work/crash-" "$work/corpus" >"$work/recording.log" 2>&1 &
recording=$!
ASAN_OPTIONS=detect_leaks=1 "$bin/fuzz_y4m" -max_total_time="$seconds" -max_len=20000 -rss_limit_mb=2560 \
  -print_final_stats=1 -artifact_prefix="$work/y4m-crash-" "$work/y4m-corpus" >"$work/y4m.log" 2>&1 || true
wait "$recording" || true
echo "recordings (CRCs repaired):"
grep -E "^Done |DONE|ERROR|SUMMARY" "$work/recording.log" || true
if ls "$work"/crash-* >/dev/null 2>&1; then
  echo "the recording fuzzer found a failing input:"; ls "$work"/crash-*; exit 1
fi
echo "the Y4M reader:"
grep -E "^Done |DONE|ERROR|SUMMARY" "$work/y4m.log" || true
if ls "$work"/y4m-crash-* >/dev/null 2>&1; then
  echo "the Y4M fuzzer found a failing input:"; ls "$work"/y4m-crash-*; exit 1
fi
