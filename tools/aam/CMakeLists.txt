# `aam`: the desktop trainer and tools. Subcommands: aam_cmd_*.cpp (commands.h lists them);
# what `aam fit` and `aam evaluate --fit` share: fit_common.*; the annotator behind
# `aam annotate`: annotate/ (a web page and its server).
add_subdirectory(annotate)
file(GLOB AAM_COMMAND_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/aam_cmd_*.cpp)
add_executable(aam aam_main.cpp fit_common.cpp ${AAM_COMMAND_SOURCES})
target_include_directories(aam PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
# aam_runtime_host: `aam inspect` reads exported models as the device programs do. aam_export
# and aam_output_file: `aam export -o`. aam_build and aam_capture: `aam build` on Y4M and
# recordings. aam_pose3d: `aam shape3d`.
target_link_libraries(aam PRIVATE aam_model aam_fit aam_export aam_output_file aam_runtime_host aam_annotate
                                  aam_build aam_pose3d CLI11::CLI11)
if(TARGET aam_capture)
  target_link_libraries(aam PRIVATE aam_capture aam_capture_image)
endif()
install(TARGETS aam RUNTIME DESTINATION bin)
