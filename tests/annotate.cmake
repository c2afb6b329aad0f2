# The annotator (tools/aam/annotate/): server tests through cpp-httplib's client, template tests,
# and a real browser test (Playwright driving Debian's Chromium; tests/browser/).
if(TARGET aam_annotate)
  aam_add_test(annotate_tests
    SOURCES annotate/annotate_server_test.cpp annotate/annotate_hostile_test.cpp
            annotate/landmark_template_test.cpp annotate/model_start_shape_test.cpp
            annotate/annotate_goal_test.cpp annotate/annotate_proposal_test.cpp
            annotate/annotate_limits_test.cpp
    LIBS aam_annotate PkgConfig::CPP_HTTPLIB)
  target_include_directories(annotate_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/annotate)
  # The SIGTERM test runs the real program.
  target_compile_definitions(annotate_tests PRIVATE AAM_TOOL="$<TARGET_FILE:aam>")
  add_dependencies(annotate_tests aam)

  # Chromium does not run under the sanitizers' runtime; node drives it from outside anyway.
  find_program(AAM_NODE node)
  if(AAM_NODE AND TARGET aam)
    add_test(NAME annotate_browser
      COMMAND ${AAM_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/browser/annotate_page.test.mjs
              $<TARGET_FILE:aam> ${AAM_DATA_DIR} ${CMAKE_BINARY_DIR}/annotate-browser)
    set_tests_properties(annotate_browser PROPERTIES
      LABELS "no-sanitizer;browser" SKIP_RETURN_CODE 77 TIMEOUT 300)
    add_test(NAME annotate_browser_issue22
      COMMAND ${AAM_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/browser/annotate_issue22.test.mjs
              $<TARGET_FILE:aam> ${AAM_DATA_DIR} ${CMAKE_BINARY_DIR}/annotate-browser)
    set_tests_properties(annotate_browser_issue22 PROPERTIES
      LABELS "no-sanitizer;browser" SKIP_RETURN_CODE 77 TIMEOUT 300)
  elseif(NOT AAM_NODE)
    message(WARNING "node not found: the annotator's browser test is not run")
  endif()
endif()

# Fuzzing what the annotator reads from outside (points bodies, template files):
# annotate/fuzz_annotate.cpp. In every build its checks run over the seed inputs; with clang,
# target annotate_fuzz is the libFuzzer binary (configure the build with
# CXXFLAGS=-fsanitize=fuzzer-no-link,address,undefined so the library is instrumented too).
if(TARGET aam_annotate)
  add_executable(annotate_fuzz_replay annotate/fuzz_annotate.cpp annotate/fuzz_replay_main.cpp)
  target_link_libraries(annotate_fuzz_replay PRIVATE aam_annotate)
  file(GLOB _annotate_seeds CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/annotate/fuzz_seeds/*/*)
  add_test(NAME annotate_fuzz_seeds COMMAND annotate_fuzz_replay ${_annotate_seeds})
  if(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    add_executable(annotate_fuzz annotate/fuzz_annotate.cpp)
    target_compile_options(annotate_fuzz PRIVATE -fsanitize=fuzzer)
    target_link_options(annotate_fuzz PRIVATE -fsanitize=fuzzer)
    target_link_libraries(annotate_fuzz PRIVATE aam_annotate)
  endif()
endif()

# aam-marks-consistency (tools/bench/marks_consistency.cpp), the measure docs/annotate.md weighs
# the annotator's proposals against. The sanitizer build does not build it (tools/CMakeLists.txt).
if(TARGET aam-marks-consistency AND NOT AAM_SANITIZE)
  add_test(NAME marks_consistency
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/annotate/marks_consistency_test.sh
            $<TARGET_FILE:aam-marks-consistency> ${AAM_DATA_DIR})
endif()
