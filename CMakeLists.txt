cmake_minimum_required(VERSION 3.20)
project(aam_avatar VERSION 0.1.0 LANGUAGES C CXX)

# One place for every build switch. The device build (cross toolchains in firmware-config/)
# turns the desktop parts off and builds the dependency-free runtime and player only.
option(AAM_BUILD_DESKTOP "Trainer, reports and desktop tools (needs Eigen and OpenCV)" ON)
option(AAM_BUILD_CAPTURE "Capture frontends and aam-capture (V4L2; libcamera if found)" ON)
option(AAM_BUILD_TESTS "Catch2 tests" ON)
option(AAM_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(AAM_FUZZ "The libFuzzer targets of tests/fuzz/ (clang; configured by tests/fuzz/build.sh)" OFF)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# Unity builds (each library's or program's files compiled as one, 8 at a time) by default: the
# headers of OpenCV, Eigen, CLI11 and JSON parsed once per batch instead of once per file took the
# Release build from 952 to 559 CPU-seconds on the 2-core machine. The runtime library stays file
# by file (its files reuse local names); the fuzz build (tests/fuzz/build.sh) compiles every file
# on its own, so a file missing an include still fails there.
# -DCMAKE_UNITY_BUILD=OFF for file-by-file incremental work.
if(NOT DEFINED CMAKE_UNITY_BUILD)
  set(CMAKE_UNITY_BUILD ON CACHE BOOL "Compile each target's files in batches (unity build)")
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
list(APPEND CMAKE_MODULE_PATH ${PROJECT_SOURCE_DIR}/cmake)

add_compile_options(-Wall -Wextra)
if(AAM_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
# The fuzz build instruments every object of the libraries for libFuzzer's coverage and with the
# sanitizers; only the fuzzers link libFuzzer itself (-fsanitize=fuzzer, tests/fuzz/), so the
# seed makers beside them keep their own main.
if(AAM_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "AAM_FUZZ needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_C_COMPILER=clang")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# Paths the tests and tools use to find the bundled data and page files.
set(AAM_DATA_DIR ${PROJECT_SOURCE_DIR}/data)

add_subdirectory(runtime)
# Every program parses its options with CLI11 (header-only); the desktop requires it, a device
# build takes it when found (capture/ asks again for the board's sysroot).
find_package(CLI11 QUIET)
# The shared output-file writer (aam-play, aam-panel-fw, aam export, aam-capture).
add_subdirectory(output)
add_subdirectory(runtime/host)  # after output/, which it links
if(AAM_BUILD_DESKTOP)
  find_package(Eigen3 3.3 REQUIRED NO_MODULE)
  find_package(OpenCVParts REQUIRED)
  find_package(CLI11 REQUIRED)
  find_package(nlohmann_json 3 REQUIRED)
  add_subdirectory(model)
endif()
if(AAM_BUILD_CAPTURE AND EXISTS ${PROJECT_SOURCE_DIR}/capture/CMakeLists.txt)
  add_subdirectory(capture)
endif()
add_subdirectory(tools)
if(AAM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(AAM_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

include(packaging)
