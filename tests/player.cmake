# Tests of the device player library (tools/play/) and aam-panel-fw.
# liblo, when found, sends the OSC packets of the loopback test (an independent implementation).
# (Not in cross builds unless pkg-config is pointed at the target: it would find the host's.)
find_package(PkgConfig QUIET)
if(PKG_CONFIG_FOUND AND (NOT CMAKE_CROSSCOMPILING OR DEFINED ENV{PKG_CONFIG_LIBDIR} OR DEFINED ENV{PKG_CONFIG_SYSROOT_DIR}))
  pkg_check_modules(AAM_TEST_LIBLO QUIET IMPORTED_TARGET liblo)
endif()

set(_player_test_dir ${CMAKE_CURRENT_SOURCE_DIR}/player)
set(_player_test_libs aam_player)
if(AAM_TEST_LIBLO_FOUND)
  list(APPEND _player_test_libs PkgConfig::AAM_TEST_LIBLO)
endif()
aam_add_test(player_tests
  SOURCES
    ${_player_test_dir}/test_clock.cpp
    ${_player_test_dir}/test_fbdev.cpp
    ${_player_test_dir}/test_live_input.cpp
    ${_player_test_dir}/test_options.cpp
    ${_player_test_dir}/test_osc.cpp
    ${_player_test_dir}/test_panel_fw.cpp
    ${_player_test_dir}/test_player.cpp
    ${_player_test_dir}/test_script.cpp
    ${_player_test_dir}/test_fuzz_replay.cpp
    ${_player_test_dir}/fuzz_player.cpp
  LIBS ${_player_test_libs})
if(AAM_TEST_LIBLO_FOUND)
  target_compile_definitions(player_tests PRIVATE AAM_TEST_HAVE_LIBLO=1)
endif()
# The tool test runs the built aam-panel-fw (not in cross builds: the emulator runs the test
# program, not the programs it starts).
if(TARGET aam-panel-fw)
  add_dependencies(player_tests aam-panel-fw)
endif()
if(NOT CMAKE_CROSSCOMPILING AND TARGET aam-panel-fw)
  target_compile_definitions(player_tests PRIVATE AAM_TEST_RUNS_TOOLS=1)
endif()

# The avatar stream around aam-play (runtime/host/): stream files, --stream-file, the UDP source,
# and the loopback call to aam-play --input stream:PORT (not in cross builds: it runs aam-play).
aam_add_test(player_stream_tests
  SOURCES ${_player_test_dir}/test_stream.cpp
  LIBS aam_runtime_host aam_stream_sequence aam_runtime_testlib
  LABELS stream)
target_include_directories(player_stream_tests PRIVATE ${_player_test_dir})
target_compile_definitions(player_stream_tests PRIVATE AAM_RUNTIME_FIXTURES="${CMAKE_CURRENT_SOURCE_DIR}/runtime/fixtures"
  AAM_STREAM_SEQUENCE="${_player_test_dir}/data/cootes-photos.params")
if(NOT CMAKE_CROSSCOMPILING)
  target_compile_definitions(player_stream_tests PRIVATE AAM_TEST_RUNS_TOOLS=1)
  add_dependencies(player_stream_tests aam-play)
endif()

# The README's avatar call between two machines: aam-track in one network namespace, aam-play
# in another, joined by a veth pair; what the board hears by default and what it ignores.
# Needs root and `ip netns` (skipped with exit 77 and the reason otherwise; with CI=true as root
# it must run: CI runs as root).
if(TARGET aam-track AND TARGET aam AND TARGET aam-play AND NOT CMAKE_CROSSCOMPILING)
  add_test(NAME "two machines: the README's avatar call between two network namespaces, and what the board does not hear"
           COMMAND bash ${_player_test_dir}/two_machines_test.sh $<TARGET_FILE:aam> $<TARGET_FILE:aam-track>
                   $<TARGET_FILE:aam-play> ${AAM_DATA_DIR})
  set_tests_properties("two machines: the README's avatar call between two network namespaces, and what the board does not hear"
    PROPERTIES LABELS "stream;netns" SKIP_RETURN_CODE 77 TIMEOUT 300)
endif()

# Replaces malloc/new to count allocations: not under ASan.
aam_add_test(player_alloc_test
  SOURCES ${_player_test_dir}/alloc_test.cpp
  LIBS aam_player aam_runtime_host aam_stream_sequence aam_runtime_testlib
  LABELS no-sanitizer)
target_compile_definitions(player_alloc_test PRIVATE AAM_RUNTIME_FIXTURES="${CMAKE_CURRENT_SOURCE_DIR}/runtime/fixtures"
  AAM_STREAM_SEQUENCE="${_player_test_dir}/data/cootes-photos.params")

# libFuzzer target for every parser of untrusted player input (clang only):
#   cmake -DCMAKE_CXX_COMPILER=clang++ ... && ./tests/fuzz_player -max_total_time=60 CORPUS
if(CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  # The library's sources are compiled again with coverage instrumentation.
  get_target_property(_player_sources aam_player SOURCES)
  get_target_property(_player_dir aam_player SOURCE_DIR)
  list(TRANSFORM _player_sources PREPEND ${_player_dir}/)
  add_executable(fuzz_player ${_player_test_dir}/fuzz_player.cpp ${_player_sources})
  target_include_directories(fuzz_player PRIVATE ${_player_dir})
  target_compile_options(fuzz_player PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(fuzz_player PRIVATE -fsanitize=fuzzer,address,undefined)
endif()

# The guest program of scripts/ci/50-player-qemu.sh (the kernel's vfb under qemu-system); the
# initramfs builder copies the shared libraries it needs.
add_executable(player_fb_probe ${_player_test_dir}/qemu/fb_probe.cpp)
target_link_libraries(player_fb_probe PRIVATE aam_player)
# Its DRM/KMS counterpart against vkms, when the player has libdrm.
get_property(_player_have_drm GLOBAL PROPERTY AAM_PLAYER_HAVE_DRM)
if(_player_have_drm)
  add_executable(player_drm_probe ${_player_test_dir}/qemu/drm_probe.cpp)
  target_link_libraries(player_drm_probe PRIVATE aam_player)
endif()

# Benchmark of the display conversion (prints figures; not a test).
add_executable(player_bench_blit ${_player_test_dir}/bench_blit.cpp)
target_link_libraries(player_bench_blit PRIVATE aam_player)
