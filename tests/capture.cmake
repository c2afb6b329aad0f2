# Capture tests (capture/, aam-capture). Fixtures in tests/capture/fixtures are recordings made
# from data/franck with aam-capture-fixture (see tests/capture/fixtures/README.md).
if(TARGET aam-capture AND TARGET aam::opencv_codecs)
  set(_cap ${CMAKE_CURRENT_SOURCE_DIR}/capture)

  # The LD_PRELOAD fake V4L2 device. Static capture code inside it stays private
  # (--exclude-libs) so it never interposes the program's own copy.
  add_library(aam_fake_v4l2 MODULE ${_cap}/fake_v4l2.cpp)
  target_link_libraries(aam_fake_v4l2 PRIVATE aam_capture_format ${CMAKE_DL_LIBS})
  set_target_properties(aam_fake_v4l2 PROPERTIES CXX_VISIBILITY_PRESET hidden PREFIX "")
  target_link_options(aam_fake_v4l2 PRIVATE -Wl,--exclude-libs,ALL)

  set(_cap_defs
    AAM_CAPTURE_PROGRAM="$<TARGET_FILE:aam-capture>"
    AAM_FAKE_V4L2_LIBRARY="$<TARGET_FILE:aam_fake_v4l2>"
    AAM_CAPTURE_FIXTURES="${_cap}/fixtures")

  aam_add_test(capture_unit_test
    SOURCES ${_cap}/convert_test.cpp ${_cap}/recording_test.cpp ${_cap}/frame_store_test.cpp ${_cap}/y4m_test.cpp
            ${_cap}/test_util.cpp
    LIBS aam_capture aam::opencv_codecs)
  target_compile_definitions(capture_unit_test PRIVATE ${_cap_defs})

  aam_add_test(capture_program_test
    SOURCES ${_cap}/replay_test.cpp ${_cap}/fake_device_test.cpp ${_cap}/test_util.cpp
    LIBS aam_capture aam::opencv_codecs)
  target_compile_definitions(capture_program_test PRIVATE ${_cap_defs})
  add_dependencies(capture_program_test aam-capture aam_fake_v4l2)

  if(AAM_CAPTURE_LIBCAMERA)
    aam_add_test(capture_libcamera_test
      SOURCES ${_cap}/libcamera_test.cpp ${_cap}/test_util.cpp
      LIBS aam_capture aam::opencv_codecs)
    target_compile_definitions(capture_libcamera_test PRIVATE ${_cap_defs})
  endif()
endif()

# The fuzz target run over the committed fixtures (the libFuzzer build, tests/fuzz/build.sh,
# explores further; see docs/capture.md).
if(TARGET fuzz_recording_inputs)
  file(GLOB _cap_fixtures ${CMAKE_CURRENT_SOURCE_DIR}/capture/fixtures/*.aamrec)
  add_test(NAME capture_fuzz_target_on_fixtures COMMAND fuzz_recording_inputs ${_cap_fixtures})
  set_tests_properties(capture_fuzz_target_on_fixtures PROPERTIES PASS_REGULAR_EXPRESSION "ran 4 inputs")
endif()
if(TARGET fuzz_y4m_inputs)
  file(GLOB _y4m_seeds ${CMAKE_CURRENT_SOURCE_DIR}/capture/fixtures/y4m/*.y4m)
  add_test(NAME capture_y4m_fuzz_target_on_seeds COMMAND fuzz_y4m_inputs ${_y4m_seeds})
  set_tests_properties(capture_y4m_fuzz_target_on_seeds PROPERTIES PASS_REGULAR_EXPRESSION "ran 3 inputs")
endif()
