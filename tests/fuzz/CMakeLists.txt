# The libFuzzer targets of the CI's fuzz stages (scripts/ci/3*-fuzz.sh and the recording fuzzer
# of 40-capture-qemu.sh), in the fuzz build only (-DAAM_FUZZ=ON with clang; tests/fuzz/build.sh
# configures it). Each links the libraries the product builds, not a list of their files, so a
# file added to a library is compiled into its fuzzers too. The top-level CMakeLists.txt
# instruments every object (-fsanitize=fuzzer-no-link, ASan, UBSan); only the fuzzers link
# libFuzzer. A fuzzer is left out when its library is (e.g. no trainer with AAM_BUILD_DESKTOP=OFF).

# aam_add_fuzzer(NAME SOURCES a.cpp... LIBS lib...)
function(aam_add_fuzzer name)
  cmake_parse_arguments(F "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${F_SOURCES})
  target_link_libraries(${name} PRIVATE ${F_LIBS})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
endfunction()

set(_fz ${PROJECT_SOURCE_DIR}/tests)
# At the build folder's top, where the stages run them ("$bin/fuzz_model", bin the folder
# tests/fuzz/build.sh prints).
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})

# The runtime: the .aamq loader and renderer, and the avatar stream decoder (30-runtime-fuzz.sh).
aam_add_fuzzer(fuzz_aamq_loader SOURCES ${_fz}/fuzz/fuzz_aamq_loader.cpp LIBS aam_runtime)
aam_add_fuzzer(fuzz_avatar_stream SOURCES ${_fz}/fuzz/fuzz_avatar_stream.cpp LIBS aam_runtime)
# The seed makers have their own main (no libFuzzer), under the sanitizers all the same.
# make_seeds writes small valid models with the runtime tests' synthetic model and .aamq writer.
if(TARGET aam_runtime_testlib)
  add_executable(make_seeds ${_fz}/fuzz/make_seeds.cpp)
  target_link_libraries(make_seeds PRIVATE aam_runtime_testlib)
else()
  message(STATUS "fuzz: no make_seeds (it links aam_runtime_testlib: AAM_BUILD_TESTS=ON)")
endif()
add_executable(make_stream_seeds ${_fz}/fuzz/fuzz_avatar_stream.cpp)
target_compile_definitions(make_stream_seeds PRIVATE AAM_STREAM_MAKE_SEEDS)
target_link_libraries(make_stream_seeds PRIVATE aam_runtime)

# The trainer's parsers of untrusted files (31-model-fuzz.sh).
if(TARGET aam_model_core)
  aam_add_fuzzer(fuzz_landmarks SOURCES ${_fz}/model/fuzz/fuzz_landmarks.cpp LIBS aam_model_core)
  aam_add_fuzzer(fuzz_model SOURCES ${_fz}/model/fuzz/fuzz_model.cpp LIBS aam_model_core)
endif()
# What the annotator reads from outside (32-annotate-fuzz.sh).
if(TARGET aam_annotate_formats)
  aam_add_fuzzer(fuzz_annotate SOURCES ${_fz}/annotate/fuzz_annotate.cpp LIBS aam_annotate_formats)
endif()
# Capture recordings, CRCs as they are (40-capture-qemu.sh) and repaired, and Y4M streams
# (33-recording-fuzz.sh), with the converters behind them.
if(TARGET aam_capture_convert)
  aam_add_fuzzer(fuzz_recording SOURCES ${PROJECT_SOURCE_DIR}/capture/fuzz/fuzz_recording.cpp
    LIBS aam_capture_convert)
  aam_add_fuzzer(fuzz_y4m SOURCES ${PROJECT_SOURCE_DIR}/capture/fuzz/fuzz_y4m.cpp LIBS aam_capture_convert)
  # Its CRC-32 is zlib's, as the reader's (aam_capture_format links zlib for both).
  aam_add_fuzzer(fuzz_recording_repaired SOURCES ${_fz}/fuzz/fuzz_recording_repaired.cpp
    LIBS aam_capture_convert)
endif()
