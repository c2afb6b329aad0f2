# `aam build` (tools/aam_cmd_build.cpp): the builder library (model/builder/, dlib) on the capture
# frontends' frames (Y4M, recordings).
if(AAM_BUILD_DESKTOP AND TARGET aam)
  target_link_libraries(aam PRIVATE aam_build aam_capture)
endif()
