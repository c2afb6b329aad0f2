# The device player library (tools/player/, used by aam-play) and the panel firmware compiler.
add_subdirectory(${CMAKE_CURRENT_SOURCE_DIR}/player ${CMAKE_CURRENT_BINARY_DIR}/player)
