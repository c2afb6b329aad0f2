# aam_runtime_host: what every host program around the runtime shares (aam-play, aam-track,
# aam-stream-send, aam-stream-bench, aam-bench, `aam inspect`): an .aamq read into aligned memory
# and loaded into an arena sized for it (aamq_file.h), a UDP socket bound for receiving
# (udp_socket.h), and the avatar stream's sinks and sources around the runtime's codec: UDP,
# stream files (avatar_stream_io.h, docs/avatar-stream.md). Standard library, POSIX and the output
# writer: no exceptions, so the board build links it as well as the desktop tools. Kept apart
# from aam_runtime, which takes nothing but the standard library.
add_library(aam_runtime_host STATIC aamq_file.cpp avatar_stream_io.cpp udp_socket.cpp)
target_include_directories(aam_runtime_host PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(aam_runtime_host PUBLIC aam_runtime aam_output_file)
target_compile_options(aam_runtime_host PRIVATE -fno-exceptions)
