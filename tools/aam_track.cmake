# aam-track (tools/aam_track.cpp, tools/track/): the fitting library on the capture frontends'
# frames, liblo for the OSC output. Desktop only: fitting needs Eigen and the float model.
if(AAM_BUILD_DESKTOP AND TARGET aam_fit AND TARGET aam_capture)
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(AAM_TRACK_LIBLO REQUIRED IMPORTED_TARGET liblo)
  add_library(aam_track STATIC track/face_tracker.cpp track/fit_doubt.cpp track/track_outputs.cpp fit_common.cpp)
  target_include_directories(aam_track PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/track ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(aam_track PUBLIC aam_fit aam_capture aam_output_file PkgConfig::AAM_TRACK_LIBLO)
  add_executable(aam-track aam_track.cpp)
  target_link_libraries(aam-track PRIVATE aam_track aam_stream CLI11::CLI11)
  install(TARGETS aam-track RUNTIME DESTINATION bin)
endif()
# aam-face-psnr: PSNR inside the tracked face and rate-distortion plots, for the avatar stream's
# comparison with H.264 (scripts/avatar-vs-h264.sh). A benchmark tool, not installed.
if(AAM_BUILD_DESKTOP AND TARGET aam_capture AND TARGET aam_model)
  add_executable(aam-face-psnr bench/face_psnr.cpp)
  target_link_libraries(aam-face-psnr PRIVATE aam_capture aam_model)
endif()
