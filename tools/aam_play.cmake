# aam-play: the device player (first part: file outputs). Only the runtime and stb_image_write
# (header-only, libstb-dev), so it cross-builds for the board with -DAAM_BUILD_DESKTOP=OFF.
find_path(AAM_STB_INCLUDE_DIR stb_image_write.h PATHS /usr/include/stb NO_CMAKE_FIND_ROOT_PATH REQUIRED)
add_executable(aam-play aam_play.cpp aam_play_output.cpp)
target_include_directories(aam-play SYSTEM PRIVATE ${AAM_STB_INCLUDE_DIR})
target_link_libraries(aam-play PRIVATE aam_runtime)
