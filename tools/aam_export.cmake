# `aam export` (tools/aam_cmd_export.cpp) needs the exporter library (model/export/).
if(TARGET aam)
  target_link_libraries(aam PRIVATE aam_export aam_output_file)  # -o through output/
endif()
