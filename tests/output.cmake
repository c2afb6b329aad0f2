# The shared output writer (output/): regular files, symlinks, FIFOs and character devices as
# targets, made in a temporary folder (no test writes to a system device by its path).
aam_add_test(output_file_tests
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/output/test_output_file.cpp
  LIBS aam_output_file)
