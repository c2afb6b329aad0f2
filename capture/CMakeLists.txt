# Capture: frame sources (V4L2, libcamera when found, recordings and raw dumps), the recording
# format, frame conversion and the output folder. Built for the board as well as the desktop:
# it needs OpenCV core+imgproc, zlib (CRC-32) and stb_image_write, not imgcodecs.
if(NOT TARGET aam::opencv_core)
  find_package(OpenCVParts QUIET)
endif()
if(NOT TARGET aam::opencv_core)
  # A board build may have only core and imgproc (FindOpenCVParts also wants imgcodecs).
  find_path(AAM_CAPTURE_CV_INCLUDE opencv2/core.hpp PATH_SUFFIXES opencv4 REQUIRED)
  find_library(AAM_CAPTURE_CV_CORE opencv_core REQUIRED)
  find_library(AAM_CAPTURE_CV_IMGPROC opencv_imgproc REQUIRED)
  add_library(aam::opencv_core INTERFACE IMPORTED GLOBAL)
  set_target_properties(aam::opencv_core PROPERTIES
    INTERFACE_INCLUDE_DIRECTORIES "${AAM_CAPTURE_CV_INCLUDE}"
    INTERFACE_LINK_LIBRARIES "${AAM_CAPTURE_CV_CORE};${AAM_CAPTURE_CV_IMGPROC}")
endif()
if(NOT TARGET CLI11::CLI11)
  find_package(CLI11 REQUIRED)
  set_target_properties(CLI11::CLI11 PROPERTIES IMPORTED_GLOBAL TRUE)  # tools/ links it too
endif()
find_package(ZLIB REQUIRED)
find_path(AAM_STB_INCLUDE_DIR stb/stb_image_write.h REQUIRED)
find_package(PkgConfig)
if(PkgConfig_FOUND)
  pkg_check_modules(LIBCAMERA IMPORTED_TARGET libcamera)
endif()

# The part without OpenCV: pixel formats, the recording reader/writer, file writing, sources
# that replay files. The LD_PRELOAD test shim links only this.
add_library(aam_capture_format STATIC
  capture_status.cpp pixel_format.cpp recording.cpp file_write.cpp replay_source.cpp y4m_source.cpp log.cpp)
target_include_directories(aam_capture_format PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(aam_capture_format PUBLIC ZLIB::ZLIB aam_output_file)  # recording.h holds an OutputFile

# The frame converters (OpenCV core+imgproc) on their own: with aam_capture_format they are all
# that the recording and Y4M fuzzers (tests/fuzz/) read and convert with.
add_library(aam_capture_convert STATIC convert.cpp)
target_link_libraries(aam_capture_convert PUBLIC aam_capture_format aam::opencv_core)

add_library(aam_capture STATIC
  v4l2_source.cpp frame_store.cpp capture_session.cpp source_choice.cpp)
target_include_directories(aam_capture PRIVATE ${AAM_STB_INCLUDE_DIR})
target_link_libraries(aam_capture PUBLIC aam_capture_convert aam_capture_format aam::opencv_core)
if(LIBCAMERA_FOUND)
  target_sources(aam_capture PRIVATE libcamera_source.cpp)
  target_link_libraries(aam_capture PRIVATE PkgConfig::LIBCAMERA)
  target_compile_definitions(aam_capture PUBLIC AAM_HAVE_LIBCAMERA=1)
  message(STATUS "capture: libcamera ${LIBCAMERA_VERSION} backend enabled")
  set(AAM_CAPTURE_LIBCAMERA ON CACHE INTERNAL "aam_capture has the libcamera backend")
else()
  message(STATUS "capture: libcamera not found, building without the libcamera backend")
  set(AAM_CAPTURE_LIBCAMERA OFF CACHE INTERNAL "aam_capture has the libcamera backend")
endif()

# A frame as the image a model reads, MJPEG decoded (imgcodecs): the desktop's aam build and
# aam-track only.
if(TARGET aam::opencv_codecs)
  add_library(aam_capture_image STATIC frame_image.cpp)
  target_link_libraries(aam_capture_image PUBLIC aam_capture aam::opencv_codecs)
endif()

# The recording reader's fuzz target. The fuzz build (-DAAM_FUZZ=ON, tests/fuzz/build.sh) makes
# it a libFuzzer binary (fuzz_recording, tests/fuzz/CMakeLists.txt); every build has
# fuzz_recording_inputs, the same target with a main that runs the files it is given (the tests
# feed it the fixtures and damaged copies).
add_executable(fuzz_recording_inputs fuzz/fuzz_recording.cpp fuzz/run_inputs.cpp)
target_link_libraries(fuzz_recording_inputs PRIVATE aam_capture)
# The Y4M reader's, the same way (fuzz_y4m, fuzz_y4m_inputs).
add_executable(fuzz_y4m_inputs fuzz/fuzz_y4m.cpp fuzz/run_inputs.cpp)
target_link_libraries(fuzz_y4m_inputs PRIVATE aam_capture)
