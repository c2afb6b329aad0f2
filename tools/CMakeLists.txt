# Each program's build lives in a small tools/<program>.cmake beside its main; the programs'
# code lives in the libraries (runtime/, model/, capture/), the mains here stay thin.
file(GLOB _aam_tool_parts CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cmake)
list(SORT _aam_tool_parts)
foreach(part ${_aam_tool_parts})
  include(${part})
endforeach()
