# The programs, one room each (docs/architecture.md): tools/<room>/ holds a program's main, its
# application code and its build. The mathematics and the device library live outside tools/
# (model/, runtime/, capture/, output/); a room uses those, never another room's files.
# Every program lands in the build's tools/ folder, whichever room it comes from (the scripts, the
# tests and the README run build/tools/<program>).
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
add_subdirectory(play)     # aam-play and aam-panel-fw: the device player (board and desktop)
add_subdirectory(stream)   # aam-stream-send, aam-stream-bench: the avatar stream without a tracker
add_subdirectory(capture)  # aam-capture, aam-capture-fixture
add_subdirectory(bench)    # aam-bench and the other benchmarks
if(AAM_BUILD_DESKTOP)
  # `aam`: train, export, fit, build, annotate (tools/aam/annotate/), ...; its build files in
  # aam-room/, since build/tools/aam is the program.
  add_subdirectory(aam aam-room)
  add_subdirectory(track)  # aam-track
endif()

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
