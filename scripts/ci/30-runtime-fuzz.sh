#!/usr/bin/env bash
# libFuzzer on the .aamq loader (tests/fuzz/fuzz_aamq_loader.cpp) with ASan and UBSan, for a
# bounded time (AAM_FUZZ_SECONDS, default 25), from small valid models and the committed fixtures.
set -euo pipefail
root=$1
seconds=${AAM_FUZZ_SECONDS:-25}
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
