# aam-play: the device player (first part: file outputs). Only the runtime and stb_image_write
# (header-only, libstb-dev), so it cross-builds for the board with -DAAM_BUILD_DESKTOP=OFF.
# The same cache variable as capture/: the folder holding stb/stb_image_write.h.
find_path(AAM_STB_INCLUDE_DIR stb/stb_image_write.h PATHS /usr/include NO_CMAKE_FIND_ROOT_PATH REQUIRED)
add_executable(aam-play aam_play.cpp aam_play_output.cpp)
target_include_directories(aam-play SYSTEM PRIVATE ${AAM_STB_INCLUDE_DIR})
target_link_libraries(aam-play PRIVATE aam_runtime aam_output_file)
# Live mode: the player library (tools/player/: inputs, pacing, fbdev/DRM displays).
target_include_directories(aam-play PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/player)
target_link_libraries(aam-play PRIVATE aam_player)
install(TARGETS aam-play RUNTIME DESTINATION bin)

# The avatar stream's tool side (tools/stream/: the UDP and stream-file sink, the UDP source and
# the stream-file reader around the runtime's codec, docs/avatar-stream.md). Standard library,
# POSIX sockets and the output writer, so the board build links it too.
add_library(aam_stream STATIC ${CMAKE_CURRENT_SOURCE_DIR}/stream/avatar_stream_io.cpp
            ${CMAKE_CURRENT_SOURCE_DIR}/stream/aamq_file.cpp)
target_include_directories(aam_stream PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/stream)
target_link_libraries(aam_stream PUBLIC aam_runtime aam_output_file)
target_compile_options(aam_stream PRIVATE -fno-exceptions)
target_link_libraries(aam-play PRIVATE aam_stream)

# Parameter sequences (text) for the stream's tests and benchmark.
add_library(aam_stream_sequence STATIC ${CMAKE_CURRENT_SOURCE_DIR}/stream/param_sequence.cpp)
target_include_directories(aam_stream_sequence PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/stream)
target_link_libraries(aam_stream_sequence PUBLIC aam_runtime)
# aam-stream-send: a parameter file as a stream file or over UDP (trying aam-play without a tracker).
add_executable(aam-stream-send ${CMAKE_CURRENT_SOURCE_DIR}/stream/stream_send.cpp)
target_link_libraries(aam-stream-send PRIVATE aam_stream aam_stream_sequence)
install(TARGETS aam-stream-send RUNTIME DESTINATION bin)
if(NOT CMAKE_CROSSCOMPILING)
  add_executable(aam-stream-bench ${CMAKE_CURRENT_SOURCE_DIR}/stream/stream_bench.cpp)
  target_link_libraries(aam-stream-bench PRIVATE aam_stream aam_stream_sequence aam_runtime)
endif()
