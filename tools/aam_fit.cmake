# `aam fit` and `aam evaluate --fit` (tools/aam_cmd_fit.cpp, aam_cmd_project.cpp, fit_common.cpp)
# need the fitting library (model/fit/).
if(AAM_BUILD_DESKTOP AND TARGET aam AND TARGET aam_fit)
  target_sources(aam PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/fit_common.cpp)
  target_link_libraries(aam PRIVATE aam_fit)
endif()
