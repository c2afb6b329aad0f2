# `aam`: the desktop trainer and tools. Subcommands: tools/aam_cmd_*.cpp. A part that needs more
# libraries (e.g. the annotator) adds them in its own tools/aam_<part>.cmake.
if(AAM_BUILD_DESKTOP)
  file(GLOB AAM_COMMAND_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/aam_cmd_*.cpp)
  # aamq_file: `aam inspect` reads exported models as the device programs do.
  add_executable(aam aam_main.cpp ${AAM_COMMAND_SOURCES} ${CMAKE_CURRENT_SOURCE_DIR}/stream/aamq_file.cpp)
  target_include_directories(aam PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(aam PRIVATE aam_model CLI11::CLI11)
  install(TARGETS aam RUNTIME DESTINATION bin)
endif()
# `aam shape3d` (tools/aam_cmd_shape3d.cpp): the 3D shape from 2D views (model/pose3d/).
if(AAM_BUILD_DESKTOP AND TARGET aam AND TARGET aam_pose3d)
  target_link_libraries(aam PRIVATE aam_pose3d)
endif()
