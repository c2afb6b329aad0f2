# aam_player: the device side of aam-play without the renderer (keyframe scripts, live stdin and
# OSC input, smoothing, Linux framebuffer and DRM/KMS output, fixed-rate clock, options and
# config file, the panel firmware compiler). Standard library only, plus libdrm when found.
# Device code: built without exceptions; errors are returned as negative errno values.
add_library(aam_player STATIC
  diagnostic.cpp
  drm_display.cpp
  fbdev_display.cpp
  frame.cpp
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
  stdin_input.cpp
  stop_signal.cpp
  target_text.cpp
  test_pattern.cpp
)
target_include_directories(aam_player PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# Frames and pixel formats are the runtime's (frame.h); the runtime is dependency-free.
target_link_libraries(aam_player PUBLIC aam_runtime)
target_compile_options(aam_player PRIVATE -fno-exceptions)

option(AAM_PLAYER_DRM "DRM/KMS output in the player (needs libdrm)" ON)
find_package(PkgConfig QUIET)
# In a cross build the host's pkg-config would report the host's libdrm: only ask it when it
# has been pointed at the target's libraries (PKG_CONFIG_LIBDIR or PKG_CONFIG_SYSROOT_DIR).
set(_player_pkg_config_usable ON)
if(CMAKE_CROSSCOMPILING AND NOT DEFINED ENV{PKG_CONFIG_LIBDIR} AND NOT DEFINED ENV{PKG_CONFIG_SYSROOT_DIR})
  set(_player_pkg_config_usable OFF)
endif()
if(AAM_PLAYER_DRM AND PKG_CONFIG_FOUND AND _player_pkg_config_usable)
  pkg_check_modules(AAM_LIBDRM QUIET IMPORTED_TARGET libdrm)
endif()
if(AAM_LIBDRM_FOUND)
  target_link_libraries(aam_player PUBLIC PkgConfig::AAM_LIBDRM)
  target_compile_definitions(aam_player PRIVATE AAM_PLAYER_HAVE_DRM=1)
  set_property(GLOBAL PROPERTY AAM_PLAYER_HAVE_DRM ON)
  message(STATUS "aam_player: DRM/KMS output with libdrm ${AAM_LIBDRM_VERSION}")
else()
  message(STATUS "aam_player: libdrm not found, DRM/KMS output left out (framebuffer only)")
endif()
