# Tests of the edge runtime (issue 3). The runtime tests need only the runtime and the
# dependency-free .aamq writer (model/export/aamq_writer.cpp, compiled in directly), so they also
# build with -DAAM_BUILD_DESKTOP=OFF for the board and run under qemu-user (scripts/ci/20-runtime-cross.sh).
# Real models come from the committed fixtures in tests/runtime/fixtures/ (exported from the
# bundled Cootes photos, see docs/runtime.md); the conformance test against the float renderer
# needs the trainer and is desktop-only.
set(_rt ${CMAKE_CURRENT_SOURCE_DIR}/runtime)
add_library(aam_runtime_testlib STATIC ${_rt}/synthetic_model.cpp ${PROJECT_SOURCE_DIR}/model/export/aamq_writer.cpp)
target_include_directories(aam_runtime_testlib PUBLIC ${_rt} ${PROJECT_SOURCE_DIR}/model/export)
target_link_libraries(aam_runtime_testlib PUBLIC aam_runtime)

aam_add_test(runtime_tests
  SOURCES ${_rt}/test_loader.cpp ${_rt}/test_raster.cpp ${_rt}/test_render.cpp ${_rt}/test_fixture.cpp
  LIBS aam_runtime_testlib
  LABELS runtime)
target_compile_definitions(runtime_tests PRIVATE AAM_RUNTIME_FIXTURES="${_rt}/fixtures")

# The avatar stream codec on the bundled man's real parameter sequences (also under qemu).
aam_add_test(runtime_stream_tests
  SOURCES ${_rt}/avatar_stream_test.cpp
  LIBS aam_runtime_testlib aam_stream_sequence
  LABELS runtime stream)
target_compile_definitions(runtime_stream_tests PRIVATE AAM_RUNTIME_FIXTURES="${_rt}/fixtures"
  AAM_STREAM_SEQUENCE="${CMAKE_CURRENT_SOURCE_DIR}/player/data/cootes-photos.params")

# Replaces malloc and operator new: cannot run under ASan.
aam_add_test(runtime_allocation_tests
  SOURCES ${_rt}/test_allocations.cpp
  LIBS aam_runtime_testlib aam_alloc_counter
  LABELS runtime no-sanitizer)
target_compile_definitions(runtime_allocation_tests PRIVATE AAM_RUNTIME_FIXTURES="${_rt}/fixtures")

# Runs the aam-play program itself: not in cross builds (the test would spawn a foreign binary).
if(NOT CMAKE_CROSSCOMPILING)
  aam_add_test(runtime_player_tests
    SOURCES ${_rt}/test_player.cpp
    LIBS aam_runtime_testlib
    LABELS runtime)
  target_compile_definitions(runtime_player_tests PRIVATE AAM_RUNTIME_FIXTURES="${_rt}/fixtures")
  add_dependencies(runtime_player_tests aam-play)
endif()

if(AAM_BUILD_DESKTOP AND TARGET aam_export)
  aam_add_test(runtime_conformance_tests
    SOURCES ${_rt}/test_conformance.cpp
    LIBS aam_export aam_runtime_testlib
    LABELS runtime desktop)
  target_compile_definitions(runtime_conformance_tests PRIVATE AAM_RUNTIME_FIXTURES="${_rt}/fixtures")
endif()

# Compares raw frame streams (the cross stage checks the board players against the native one).
if(NOT CMAKE_CROSSCOMPILING)
  add_executable(aam-frame-psnr ${_rt}/frame_psnr.cpp)
endif()

# aam-bench runs on a real model and its runtime rows show 0.0 heap allocations per frame (the
# counter is left out of sanitizer builds, hence the label).
if(NOT CMAKE_CROSSCOMPILING AND TARGET aam-bench)
  add_test(NAME runtime_bench_runs
    COMMAND aam-bench --aamq ${_rt}/fixtures/cootes-colour.aamq --frames 5)
  set_tests_properties(runtime_bench_runs PROPERTIES LABELS "runtime;no-sanitizer"
    PASS_REGULAR_EXPRESSION "240x240 rgb565 +[0-9.]+ +[0-9.]+ +[0-9]+ +0\\.0 ")
endif()
