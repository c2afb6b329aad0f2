# aam-track (aam_track.cpp; the tracker face_tracker.*, its doubt about a fit fit_doubt.*, its
# outputs track_outputs.*): the fitting library on the capture frontends' frames, the 3D shape's
# head angles (aam_pose3d), liblo for the OSC output, the avatar stream's sinks. Desktop only: fitting needs Eigen and the float model.
if(TARGET aam_fit AND TARGET aam_capture)
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(AAM_TRACK_LIBLO REQUIRED IMPORTED_TARGET liblo)
  add_library(aam_track STATIC face_tracker.cpp fit_doubt.cpp track_outputs.cpp stream_output.cpp)
  target_include_directories(aam_track PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(aam_track PUBLIC aam_fit aam_capture aam_output_file aam_runtime_host aam_pose3d PkgConfig::AAM_TRACK_LIBLO)
  add_executable(aam-track aam_track.cpp track_args.cpp track_run.cpp)
  target_link_libraries(aam-track PRIVATE aam_track aam_capture_image aam_runtime_host CLI11::CLI11)
  install(TARGETS aam-track RUNTIME DESTINATION bin)
endif()
