# aam build (model/builder/): the 68-point measures on the bundled videos' checked marks, dlib's
# landmarker on their frames; the command on the committed clips and on bad input.
if(AAM_BUILD_DESKTOP AND TARGET aam_build)
  aam_add_test(aam_build_tests SOURCES builder/ibug68_test.cpp LIBS aam_build)
endif()
if(AAM_BUILD_DESKTOP AND TARGET aam AND TARGET aam-track)
  add_test(NAME "aam build: the clips give models that track them, the blink is chosen, bad input refused"
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/builder/build_cli_test.sh $<TARGET_FILE:aam> $<TARGET_FILE:aam-track>
                   ${AAM_DATA_DIR})
  if(AAM_SANITIZE)
    # The same steps on fewer frames (build_cli_test.sh says which); the whole test runs in Release.
    set_tests_properties("aam build: the clips give models that track them, the blink is chosen, bad input refused"
                         PROPERTIES ENVIRONMENT AAM_TEST_UNDER_SANITIZERS=1)
  endif()
endif()
if(AAM_BUILD_DESKTOP AND TARGET aam AND TARGET aam-hand-marks)
  add_test(NAME "aam-hand-marks: dlib and the built model against the man's hand marks"
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/builder/hand_marks_test.sh $<TARGET_FILE:aam> $<TARGET_FILE:aam-hand-marks>
                   ${AAM_DATA_DIR})
  if(AAM_SANITIZE)
    # 4 photos measured instead of 22 (hand_marks_test.sh says why); the Release suite runs it all.
    set_tests_properties("aam-hand-marks: dlib and the built model against the man's hand marks"
                         PROPERTIES ENVIRONMENT AAM_TEST_UNDER_SANITIZERS=1)
  endif()
endif()
