# The benchmarks: programs that print figures (speed, memory, quality), run by hand or by the
# scripts that compare with other tools; none is installed.

# aam-bench: runtime speed and allocations per frame; on the desktop also the float reference
# renderer and the plain OpenCV way (opencv_baseline.cpp) in the same process. The allocation
# counter (alloc_counter.cpp) replaces malloc for the whole program, so it is left out of
# sanitizer builds, where ASan owns malloc; the runtime's zero-allocation test links it too.
add_library(aam_alloc_counter OBJECT alloc_counter.cpp)
target_include_directories(aam_alloc_counter PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})

# Its options through CLI11 as every program's: a device build without CLI11 leaves it out.
if(TARGET CLI11::CLI11)
  add_executable(aam-bench aam_bench.cpp render_bench.cpp)
  target_link_libraries(aam-bench PRIVATE aam_runtime aam_runtime_host CLI11::CLI11)
  if(NOT AAM_SANITIZE)
    target_link_libraries(aam-bench PRIVATE aam_alloc_counter)
    target_compile_definitions(aam-bench PRIVATE AAM_BENCH_COUNT_ALLOCATIONS)
  endif()
  if(AAM_BUILD_DESKTOP)
    target_sources(aam-bench PRIVATE render_bench_float.cpp opencv_baseline.cpp)
    target_link_libraries(aam-bench PRIVATE aam_export)
    target_compile_definitions(aam-bench PRIVATE AAM_BENCH_FLOAT AAM_DATA_DIR="${AAM_DATA_DIR}")
  endif()
else()
  message(STATUS "aam-bench left out: CLI11 not found (libcli11-dev)")
endif()

if(AAM_BUILD_DESKTOP)
  # aam-train-bench: training time at scale (1,000 photos of 40,000 pixels by default).
  add_executable(aam-train-bench aam_train_bench.cpp)
  target_link_libraries(aam-train-bench PRIVATE aam_model CLI11::CLI11)
  target_compile_definitions(aam-train-bench PRIVATE AAM_DATA_DIR="${AAM_DATA_DIR}")

  # aam-marks-consistency: how consistently a photo set is marked, the floor for measuring the
  # annotator's proposals against its marks (docs/annotate.md).
  add_executable(aam-marks-consistency marks_consistency.cpp mark_tally.cpp)
  target_link_libraries(aam-marks-consistency PRIVATE aam_model CLI11::CLI11)

  # aam-hand-marks: a built model's fits and dlib's points against independent hand marks at
  # the points both schemes share (docs/build.md, scripts/hand-marks-bench.sh).
  if(TARGET aam_build)
    add_executable(aam-hand-marks hand_marks.cpp)
    target_link_libraries(aam-hand-marks PRIVATE aam_build CLI11::CLI11)
  endif()
endif()

# aam-face-psnr: PSNR inside the tracked face and rate-distortion plots, for the avatar stream's
# comparison with H.264 (scripts/avatar-vs-h264.sh).
if(AAM_BUILD_DESKTOP AND TARGET aam_capture AND TARGET aam_model)
  add_executable(aam-face-psnr face_psnr.cpp)
  target_link_libraries(aam-face-psnr PRIVATE aam_capture aam_model CLI11::CLI11)
endif()

# aam-fit-baseline: OpenCV contrib's FacemarkAAM on our fitting protocol, to compare with
# `aam evaluate --fit` (facemark_baseline.cpp). Optional: built only when the
# opencv_face module is installed (Debian 12: libopencv-contrib-dev), silently skipped otherwise.
# Looked up directly because Debian 12 ships OpenCVConfig.cmake only with the full libopencv-dev
# (cmake/FindOpenCVParts.cmake). A benchmark run by hand: not part of the tests or the install.
if(AAM_BUILD_DESKTOP AND TARGET aam_fit)
  find_path(AAM_OPENCV_FACE_INCLUDE_DIR opencv2/face/facemarkAAM.hpp PATH_SUFFIXES opencv4)
  find_library(AAM_OPENCV_FACE_LIBRARY opencv_face)
  mark_as_advanced(AAM_OPENCV_FACE_INCLUDE_DIR AAM_OPENCV_FACE_LIBRARY)
  if(AAM_OPENCV_FACE_INCLUDE_DIR AND AAM_OPENCV_FACE_LIBRARY)
    add_executable(aam-fit-baseline facemark_baseline.cpp)
    target_include_directories(aam-fit-baseline PRIVATE ${AAM_OPENCV_FACE_INCLUDE_DIR})
    target_link_libraries(aam-fit-baseline PRIVATE aam_fit ${AAM_OPENCV_FACE_LIBRARY} CLI11::CLI11)
    target_compile_definitions(aam-fit-baseline PRIVATE AAM_DATA_DIR="${AAM_DATA_DIR}")
  endif()
endif()
