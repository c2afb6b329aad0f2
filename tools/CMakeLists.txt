# Each program's build lives in a small tools/<program>.cmake beside its main; the programs'
# code lives in the libraries (runtime/, model/, capture/), the mains here stay thin.
file(GLOB _aam_tool_parts CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cmake)
list(SORT _aam_tool_parts)
foreach(part ${_aam_tool_parts})
  include(${part})
endforeach()

# The sanitizer build (scripts/ci/10-sanitizers.sh) exists to run the tests: the benchmark and
# fixture-making programs no test runs stay out of its default target (built on request;
# aam-face-psnr is not among them: the call-in-another-light test runs it).
if(AAM_SANITIZE)
  foreach(_aam_unrun aam-train-bench aam-capture-fixture aam-stream-bench aam-marks-consistency)
    if(TARGET ${_aam_unrun})
      set_target_properties(${_aam_unrun} PROPERTIES EXCLUDE_FROM_ALL TRUE)
    endif()
  endforeach()
endif()
