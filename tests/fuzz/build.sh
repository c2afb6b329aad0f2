#!/usr/bin/env bash
# Builds the libFuzzer targets of the CI's fuzz stages (scripts/ci/3*-fuzz.sh and the recording
# fuzzer of 40-capture-qemu.sh) with clang, ASan and UBSan, into one build folder that they share
# (AAM_FUZZ_BUILD, default REPO_ROOT/build-fuzz), and prints that folder.
#   Usage: tests/fuzz/build.sh REPO_ROOT TARGET...
# Each source file is compiled once, to an object that every target needing it links, and ninja
# compiles them on every core: each stage used to give all its files to one clang++ command, one
# file after another on one core, and the runtime's, model's and capture's files were compiled
# again for every target that used them (3 to 4 times each). The objects are instrumented with
# -fsanitize=fuzzer-no-link (coverage for libFuzzer, as -fsanitize=fuzzer gave them before); the
# fuzzers link with -fsanitize=fuzzer, the seed makers (make_seeds, make_stream_seeds) without
# libFuzzer but with ASan and UBSan, so the seeds are made under the sanitizers too.
# One include path serves every file: the folders' header names do not collide.
set -euo pipefail
root=${1:?usage: tests/fuzz/build.sh REPO_ROOT TARGET...}
shift
out=${AAM_FUZZ_BUILD:-$root/build-fuzz}
mkdir -p "$out"

includes="-I$root/model -I$root/tools/aam/annotate -I$root/runtime/include -I$root/runtime/src -I$root/output"
includes+=" -I$root/capture -I$root/model/export -I$root/tests/runtime -I/usr/include/eigen3 -I/usr/include/opencv4"
runtime=$(cd "$root" && echo runtime/src/*.cpp)
capture_rec="output/output_file.cpp $(cd "$root" && echo capture/{capture_status,pixel_format,recording,file_write,log,convert}.cpp)"
model_io="model/file_io.cpp model/error.cpp output/output_file.cpp"

# target  link (fuzzer or plain)  libraries  sources (relative to the root; a source with
# @DEFINE after it is compiled with -DDEFINE into an object of its own)
targets=(
  "fuzz_aamq_loader|fuzzer||$runtime tests/fuzz/fuzz_aamq_loader.cpp"
  "make_seeds|plain||$runtime model/export/aamq_writer.cpp tests/runtime/synthetic_model.cpp tests/fuzz/make_seeds.cpp"
  "fuzz_avatar_stream|fuzzer||$runtime tests/fuzz/fuzz_avatar_stream.cpp"
  "make_stream_seeds|plain||$runtime tests/fuzz/fuzz_avatar_stream.cpp@AAM_STREAM_MAKE_SEEDS"
  "fuzz_landmarks|fuzzer|-lopencv_core -lopencv_imgproc|tests/model/fuzz/fuzz_landmarks.cpp model/landmarks.cpp model/mesh.cpp $model_io"
  "fuzz_model|fuzzer||tests/model/fuzz/fuzz_model.cpp model/aam_model.cpp model/frame_limits.cpp $model_io runtime/src/crc32.cpp"
  "fuzz_annotate|fuzzer|-lopencv_core|tests/annotate/fuzz_annotate.cpp tools/aam/annotate/points_json.cpp tools/aam/annotate/landmark_template.cpp tools/aam/annotate/builtin_templates.cpp model/landmarks.cpp model/aam_model.cpp model/frame_limits.cpp $model_io runtime/src/crc32.cpp"
  "fuzz_recording_repaired|fuzzer|-lz -lopencv_core -lopencv_imgproc|tests/fuzz/fuzz_recording_repaired.cpp $capture_rec"
  "fuzz_y4m|fuzzer|-lz -lopencv_core -lopencv_imgproc|capture/fuzz/fuzz_y4m.cpp capture/y4m_source.cpp capture/replay_source.cpp $capture_rec"
  "fuzz_recording|fuzzer|-lz -lopencv_core -lopencv_imgproc|capture/fuzz/fuzz_recording.cpp $capture_rec"
)

{
  echo "cxxflags = -std=c++20 -O1 -g -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined $includes"
  echo "rule cxx"
  echo "  command = clang++ \$cxxflags \$defines -MD -MF \$out.d -c \$in -o \$out"
  echo "  depfile = \$out.d"
  echo "  deps = gcc"
  echo "  description = clang++ \$in"
  echo "rule link"
  echo "  command = clang++ \$linkflags -fno-sanitize-recover=undefined \$in -o \$out \$libs"
  echo "  description = link \$out"
  declare -A seen=()
  for t in "${targets[@]}"; do
    IFS='|' read -r name kind libs sources <<<"$t"
    objects=()
    for s in $sources; do
      src=${s%@*} define=
      [ "$s" = "$src" ] || define=${s#*@}
      obj="obj/${src%.cpp}${define:+.$define}.o"
      objects+=("$obj")
      [ -z "${seen[$obj]:-}" ] || continue
      seen[$obj]=1
      echo "build $obj: cxx $root/$src"
      [ -z "$define" ] || echo "  defines = -D$define"
    done
    echo "build $name: link ${objects[*]}"
    if [ "$kind" = fuzzer ]; then
      echo "  linkflags = -fsanitize=fuzzer,address,undefined"
    else
      echo "  linkflags = -fsanitize=address,undefined"
    fi
    echo "  libs = $libs"
  done
} >"$out/build.ninja.new"
# Rewritten only when it changed, so that ninja sees the same build file and does nothing twice.
if cmp -s "$out/build.ninja.new" "$out/build.ninja"; then rm "$out/build.ninja.new"; else mv "$out/build.ninja.new" "$out/build.ninja"; fi
ninja -C "$out" -j "$(nproc)" "$@" >&2
echo "$out"
