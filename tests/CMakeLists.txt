# Catch2 v2 (Debian 12). Its main is compiled once, in its own object library, because that
# translation unit takes about 20 s at -O2. Test sets live in tests/<area>.cmake files.
find_package(Catch2 2 REQUIRED)
include(Catch)

add_library(aam_catch_main OBJECT catch_main.cpp)
target_link_libraries(aam_catch_main PUBLIC Catch2::Catch2)
# Catch2's own implementation (the runner, reporters) is not what the tests test: compiled at -O1
# and without the sanitizers' instrumentation it takes 12 s instead of 51 s in the sanitizer
# build. The test files, which hold every assertion, keep the build's flags.
target_compile_options(aam_catch_main PRIVATE -O1 $<$<BOOL:${AAM_SANITIZE}>:-fno-sanitize=all>)

# aam_add_test(NAME SOURCES a.cpp b.cpp LIBS lib1 lib2 [LABELS l1 l2])
# -w NoTests makes a discovered test that runs nothing fail (Catch2 v2 splits names at ';').
function(aam_add_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${T_SOURCES} $<TARGET_OBJECTS:aam_catch_main>)
  # Built as the project is, in unity batches when it is (CMakeLists.txt): a test set's files
  # give their file-local helpers names of their own (a shared one lives in a header).
  target_link_libraries(${name} PRIVATE Catch2::Catch2 ${T_LIBS})
  target_compile_definitions(${name} PRIVATE
    AAM_DATA_DIR="${AAM_DATA_DIR}" AAM_BINARY_DIR="${PROJECT_BINARY_DIR}")
  set(_props)
  if(T_LABELS)
    set(_props PROPERTIES LABELS "${T_LABELS}")
  endif()
  catch_discover_tests(${name} EXTRA_ARGS -w NoTests ${_props})
endfunction()

file(GLOB _aam_test_parts CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cmake)
list(SORT _aam_test_parts)
foreach(part ${_aam_test_parts})
  include(${part})
endforeach()
