# The shared output writer (output/): regular files, symlinks, FIFOs and character devices as
# targets, made in a temporary folder (no test writes to a system device by its path).
aam_add_test(output_file_tests
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/output/test_output_file.cpp
  LIBS aam_output_file)

# `aam export -o` through the same writer (desktop build: trains a model of the bundled photos).
if(TARGET aam)
  aam_add_test(output_export_tests
    SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/output/test_export_output.cpp
    LABELS desktop)
  target_compile_definitions(output_export_tests PRIVATE AAM_TOOL="$<TARGET_FILE:aam>")
  add_dependencies(output_export_tests aam)
endif()
