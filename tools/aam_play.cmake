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
