# aam_output_file: how every program writes a file it was given with -o (aam-play, aam-panel-fw,
# aam export, aam-capture). Standard library and POSIX only, no exceptions, so the board build
# (AAM_BUILD_DESKTOP=OFF) links it as well as the desktop tools. Not part of runtime/, which
# takes nothing but the standard library.
add_library(aam_output_file STATIC output_file.cpp)
target_include_directories(aam_output_file PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(aam_output_file PRIVATE -fno-exceptions)
