# The annotator (tools/annotate/: a program with a web page, not the model's mathematics) and
# `aam annotate` (tools/aam_cmd_annotate.cpp), which links it.
if(AAM_BUILD_DESKTOP)
  add_subdirectory(${CMAKE_CURRENT_SOURCE_DIR}/annotate ${CMAKE_CURRENT_BINARY_DIR}/annotate)
endif()
if(AAM_BUILD_DESKTOP AND TARGET aam AND TARGET aam_annotate)
  target_link_libraries(aam PRIVATE aam_annotate)
endif()
# aam-marks-consistency: how consistently a photo set is marked, the floor for measuring the
# annotator's proposals against its marks (docs/annotate.md). A benchmark tool, not installed.
if(AAM_BUILD_DESKTOP AND TARGET aam_model)
  add_executable(aam-marks-consistency bench/marks_consistency.cpp)
  target_link_libraries(aam-marks-consistency PRIVATE aam_model CLI11::CLI11)
endif()
