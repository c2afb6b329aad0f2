# `aam annotate` (tools/aam_cmd_annotate.cpp) needs the annotator library (model/annotate/).
if(AAM_BUILD_DESKTOP AND TARGET aam AND TARGET aam_annotate)
  target_link_libraries(aam PRIVATE aam_annotate)
endif()
