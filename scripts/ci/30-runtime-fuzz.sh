#!/usr/bin/env bash
# libFuzzer on the .aamq loader (tests/fuzz/fuzz_aamq_loader.cpp) with ASan and UBSan, for a
# bounded time (AAM_FUZZ_SECONDS, default 10), from small valid models and the committed fixtures;
# and on the avatar stream decoder (tests/fuzz/fuzz_avatar_stream.cpp: stream files and UDP
# packets, as they are and with their CRCs repaired) for AAM_STREAM_FUZZ_SECONDS (default 8),
# from stream files of the bundled man's real parameter sequence.
# The targets come from the fuzz stages' shared build (tests/fuzz/build.sh: each file compiled
# once, on every core). The two fuzzers run at the same time, one a core, each for its own time.
set -euo pipefail
root=$1
seconds=${AAM_FUZZ_SECONDS:-10}
stream_seconds=${AAM_STREAM_FUZZ_SECONDS:-8}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
bin=$(bash "$root/tests/fuzz/build.sh" "$root" fuzz_aamq_loader make_seeds fuzz_avatar_stream make_stream_seeds)
mkdir -p "$work/corpus" "$work/stream-corpus"
"$bin/make_seeds" "$work/corpus"
cp "$root"/tests/runtime/fixtures/*.aamq "$work/corpus/" 2>/dev/null || true
"$bin/make_stream_seeds" "$root/tests/player/data/cootes-photos.params" "$work/stream-corpus"
echo "-- fuzzing the .aamq loader for $seconds s from $(ls "$work/corpus" | wc -l) seeds and the avatar stream decoder for $stream_seconds s from $(ls "$work/stream-corpus" | wc -l) seeds, at once"
cd "$work"
"$bin/fuzz_aamq_loader" -max_total_time="$seconds" -timeout=20 -rss_limit_mb=2048 -max_len=65536 \
  -print_final_stats=1 corpus >loader.log 2>&1 &
loader=$!
stream_status=0
"$bin/fuzz_avatar_stream" -max_total_time="$stream_seconds" -timeout=20 -rss_limit_mb=2048 -max_len=16384 \
  -print_final_stats=1 stream-corpus >stream.log 2>&1 || stream_status=$?
loader_status=0
wait "$loader" || loader_status=$?
echo "-- the .aamq loader (exit $loader_status)"
tail -25 loader.log
echo "-- the avatar stream decoder (exit $stream_status)"
tail -25 stream.log
if [ "$loader_status" -ne 0 ] || [ "$stream_status" -ne 0 ]; then
  echo "30-runtime-fuzz: a fuzzer failed (inputs: $(ls "$work"/crash-* "$work"/leak-* "$work"/timeout-* "$work"/oom-* 2>/dev/null))"; exit 1
fi
