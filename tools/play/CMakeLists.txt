# The player's room: aam-play (aam_play.cpp, the outputs of its file modes aam_play_output.*, and
# the library below) and aam-panel-fw, the compiler of the display's panel firmware, which shares
# the library's diagnostics. Standard library, the runtime, stb_image_write (header-only,
# libstb-dev) and libdrm when found, so it cross-builds for the board with -DAAM_BUILD_DESKTOP=OFF.
# aam_player: the device side of aam-play without the renderer (keyframe scripts, live stdin and
# OSC input, smoothing, Linux framebuffer and DRM/KMS output, fixed-rate clock, options and
# config file, the panel firmware compiler). Standard library only, plus libdrm when found.
# Device code: built without exceptions; errors are returned as negative errno values.
add_library(aam_player STATIC
  player_diagnostic.cpp
  drm_display.cpp
  fbdev_display.cpp
  player_frame.cpp
  frame_clock.cpp
  input_faults.cpp
  keyframe_script.cpp
  live_target.cpp
  osc.cpp
  panel_firmware.cpp
  parameter_space.cpp
  player.cpp
  player_options.cpp
  screen_layout.cpp
  sender_allow.cpp
  stdin_input.cpp
  stop_signal.cpp
  target_text.cpp
  test_pattern.cpp
)
target_include_directories(aam_player PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# Frames and pixel formats are the runtime's (player_frame.h); the runtime is dependency-free.
target_link_libraries(aam_player PUBLIC aam_runtime PRIVATE aam_runtime_host aam_output_file)
target_compile_options(aam_player PRIVATE -fno-exceptions)

option(AAM_PLAYER_DRM "DRM/KMS output in the player (needs libdrm)" ON)
find_package(PkgConfig QUIET)
# A cross build finds the board's libdrm in AAM_SYSROOT (unpacked arm64/armhf packages, given to
# the toolchain files) or wherever PKG_CONFIG_LIBDIR/PKG_CONFIG_SYSROOT_DIR point. pkg-config is
# pointed at AAM_SYSROOT here, right before asking it: a toolchain file's set(ENV ...) is undone
# by CMake's compiler checks, which run the toolchain file again without AAM_SYSROOT.
if(CMAKE_CROSSCOMPILING AND AAM_SYSROOT)
  set(ENV{PKG_CONFIG_LIBDIR} "${AAM_SYSROOT}/usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/pkgconfig:${AAM_SYSROOT}/usr/share/pkgconfig")
  set(ENV{PKG_CONFIG_SYSROOT_DIR} "${AAM_SYSROOT}")
endif()
# Otherwise, in a cross build the host's pkg-config would report the host's libdrm: only ask it
# when it has been pointed at the target's libraries.
set(_player_pkg_config_usable ON)
if(CMAKE_CROSSCOMPILING AND NOT DEFINED ENV{PKG_CONFIG_LIBDIR} AND NOT DEFINED ENV{PKG_CONFIG_SYSROOT_DIR})
  set(_player_pkg_config_usable OFF)
endif()
if(AAM_PLAYER_DRM AND PKG_CONFIG_FOUND AND _player_pkg_config_usable)
  pkg_check_modules(AAM_LIBDRM QUIET libdrm)
endif()
if(AAM_LIBDRM_FOUND)
  # The library file itself, from the folders pkg-config names: pkg-config's imported target
  # would look for it only under CMAKE_FIND_ROOT_PATH, which need not hold the sysroot, and
  # then link a bare -ldrm that the cross linker cannot find.
  find_library(AAM_LIBDRM_FILE NAMES drm HINTS ${AAM_LIBDRM_LIBRARY_DIRS} NO_DEFAULT_PATH NO_CMAKE_FIND_ROOT_PATH)
  if(NOT AAM_LIBDRM_FILE AND NOT CMAKE_CROSSCOMPILING)
    find_library(AAM_LIBDRM_FILE NAMES drm)  # native: the system's library folders
  endif()
  if(NOT AAM_LIBDRM_FILE)
    message(FATAL_ERROR "aam_player: pkg-config reports libdrm ${AAM_LIBDRM_VERSION}, but libdrm.so is not in "
                        "'${AAM_LIBDRM_LIBRARY_DIRS}' (install libdrm-dev for the target there, or -DAAM_PLAYER_DRM=OFF)")
  endif()
  target_include_directories(aam_player SYSTEM PUBLIC ${AAM_LIBDRM_INCLUDE_DIRS})
  target_link_libraries(aam_player PUBLIC ${AAM_LIBDRM_FILE})
  target_compile_definitions(aam_player PRIVATE AAM_PLAYER_HAVE_DRM=1)
  set_property(GLOBAL PROPERTY AAM_PLAYER_HAVE_DRM ON)
  message(STATUS "aam_player: DRM/KMS output with libdrm ${AAM_LIBDRM_VERSION} (${AAM_LIBDRM_FILE})")
else()
  message(STATUS "aam_player: libdrm not found, DRM/KMS output left out (framebuffer only)")
endif()

# The same cache variable as capture/: the folder holding stb/stb_image_write.h.
find_path(AAM_STB_INCLUDE_DIR stb/stb_image_write.h PATHS /usr/include NO_CMAKE_FIND_ROOT_PATH REQUIRED)
add_executable(aam-play aam_play.cpp aam_play_output.cpp play_args.cpp params_line.cpp batch_modes.cpp live_mode.cpp)
target_include_directories(aam-play SYSTEM PRIVATE ${AAM_STB_INCLUDE_DIR})
target_link_libraries(aam-play PRIVATE aam_player aam_runtime_host aam_runtime aam_output_file)
install(TARGETS aam-play RUNTIME DESTINATION bin)

# aam-panel-fw: a panel init sequence (firmware-config/panels/*.txt) compiled into the firmware
# file of the kernel's panel-mipi-dbi driver. Part of the device build too, so a board can
# compile its own panel file. Its options are CLI11's (header-only); a device build without it
# leaves the tool out and says so.
if(TARGET CLI11::CLI11)
  add_executable(aam-panel-fw aam_panel_fw.cpp)
  target_link_libraries(aam-panel-fw PRIVATE aam_player aam_output_file CLI11::CLI11)
  install(TARGETS aam-panel-fw RUNTIME DESTINATION bin)
else()
  message(STATUS "aam-panel-fw left out: CLI11 not found (libcli11-dev)")
endif()
