#!/usr/bin/env bash
# libFuzzer on the .aamq loader (tests/fuzz/fuzz_aamq_loader.cpp) with ASan and UBSan, for a
# bounded time (AAM_FUZZ_SECONDS, default 10), from small valid models and the committed fixtures;
# then on the avatar stream decoder (tests/fuzz/fuzz_avatar_stream.cpp: stream files and UDP
# packets, as they are and with their CRCs repaired) for AAM_STREAM_FUZZ_SECONDS (default 8),
# from stream files of the bundled man's real parameter sequence.
set -euo pipefail
root=$1
seconds=${AAM_FUZZ_SECONDS:-10}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
flags=(-std=c++20 -O1 -g -I"$root/runtime/include" -I"$root/runtime/src")
runtime_sources=("$root"/runtime/src/*.cpp)
clang++ "${flags[@]}" -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined \
  "${runtime_sources[@]}" "$root/tests/fuzz/fuzz_aamq_loader.cpp" -o "$work/fuzz_aamq_loader"
clang++ "${flags[@]}" -I"$root/model/export" -I"$root/tests/runtime" \
  "${runtime_sources[@]}" "$root/model/export/aamq_writer.cpp" "$root/tests/runtime/synthetic_model.cpp" \
  "$root/tests/fuzz/make_seeds.cpp" -o "$work/make_seeds"
mkdir -p "$work/corpus"
"$work/make_seeds" "$work/corpus"
cp "$root"/tests/runtime/fixtures/*.aamq "$work/corpus/" 2>/dev/null || true
echo "-- fuzzing the .aamq loader for $seconds s from $(ls "$work/corpus" | wc -l) seeds"
cd "$work"
./fuzz_aamq_loader -max_total_time="$seconds" -timeout=20 -rss_limit_mb=2048 -max_len=65536 \
  -print_final_stats=1 corpus 2>&1 | tail -25

clang++ "${flags[@]}" -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined \
  "${runtime_sources[@]}" "$root/tests/fuzz/fuzz_avatar_stream.cpp" -o "$work/fuzz_avatar_stream"
clang++ "${flags[@]}" -DAAM_STREAM_MAKE_SEEDS \
  "${runtime_sources[@]}" "$root/tests/fuzz/fuzz_avatar_stream.cpp" -o "$work/make_stream_seeds"
mkdir -p "$work/stream-corpus"
"$work/make_stream_seeds" "$root/tests/player/data/cootes-photos.params" "$work/stream-corpus"
stream_seconds=${AAM_STREAM_FUZZ_SECONDS:-8}
echo "-- fuzzing the avatar stream decoder for $stream_seconds s from $(ls "$work/stream-corpus" | wc -l) seeds"
./fuzz_avatar_stream -max_total_time="$stream_seconds" -timeout=20 -rss_limit_mb=2048 -max_len=16384 \
  -print_final_stats=1 stream-corpus 2>&1 | tail -25
