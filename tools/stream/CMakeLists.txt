# The avatar stream without a tracker: aam-stream-send (a parameter sequence as a stream file or
# over UDP, to try aam-play), aam-stream-bench (rate and quality of the stream's coding) and
# aam-stream-contexts (version 5's starting odds, measured from version 4 calls). The
# stream's codec is the runtime's (runtime/src/avatar_stream.cpp), its sinks and sources
# runtime/host/; this room adds the parameter sequences (param_sequence.*, a text file of c,
# written by make_sequence.py from real photos) that the two programs and the stream's tests read.
add_library(aam_stream_sequence STATIC param_sequence.cpp)
target_include_directories(aam_stream_sequence PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(aam_stream_sequence PUBLIC aam_runtime)

# Parses its options with CLI11 (header-only), which the desktop always has; a device build
# without it leaves this sender out (the board receives streams, it need not make them).
if(TARGET CLI11::CLI11)
  add_executable(aam-stream-send stream_send.cpp)
  target_link_libraries(aam-stream-send PRIVATE aam_runtime_host aam_stream_sequence CLI11::CLI11)
  install(TARGETS aam-stream-send RUNTIME DESTINATION bin)
endif()
if(NOT CMAKE_CROSSCOMPILING AND TARGET CLI11::CLI11)
  add_executable(aam-stream-bench stream_bench.cpp)
  target_link_libraries(aam-stream-bench PRIVATE aam_runtime_host aam_stream_sequence aam_runtime CLI11::CLI11)
  add_executable(aam-stream-contexts stream_contexts.cpp)
  target_link_libraries(aam-stream-contexts PRIVATE aam_runtime_host aam_runtime CLI11::CLI11)
endif()
