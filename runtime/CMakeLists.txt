# The dependency-free edge runtime: .aamq loader (docs/aamq-format.md) and fixed-point renderer
# (docs/runtime.md). Only the C++ standard library, no exceptions, no RTTI, no allocation after
# load, so it builds for the board with any cross compiler (firmware-config/toolchains/).
add_library(aam_runtime STATIC
  src/avatar_stream.cpp
  src/crc32.cpp
  src/head_pose.cpp
  src/model.cpp
  src/pixel_formats.cpp
  src/raster.cpp
  src/renderer.cpp
  src/shape_from_c.cpp
  src/status.cpp
  src/texture_from_c.cpp
  src/triangle_walk.cpp)
target_include_directories(aam_runtime PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                       PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
# Its files keep file-local names of the same spelling (format constants, helpers): never one unity file.
set_target_properties(aam_runtime PROPERTIES UNITY_BUILD OFF)
target_compile_options(aam_runtime PRIVATE -fno-exceptions -fno-rtti -ffp-contract=off)
