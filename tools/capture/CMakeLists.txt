# aam-capture (aam_capture.cpp: the capture frontends of capture/ from the command line) and the
# fixture maker for its tests (aam_capture_fixture.cpp, desktop only: it reads JPEGs with imgcodecs).
if(TARGET aam_capture)
  add_executable(aam-capture aam_capture.cpp)
  target_link_libraries(aam-capture PRIVATE aam_capture CLI11::CLI11)
  install(TARGETS aam-capture RUNTIME DESTINATION bin)
  if(TARGET aam::opencv_codecs)
    add_executable(aam-capture-fixture aam_capture_fixture.cpp)
    target_link_libraries(aam-capture-fixture PRIVATE aam_capture aam::opencv_codecs CLI11::CLI11)
  endif()
endif()
