# aam-bench: runtime speed and allocations per frame; on the desktop also the float reference
# renderer and the plain OpenCV way (tools/bench/opencv_baseline.cpp) in the same process.
# The allocation counter (tools/bench/alloc_counter.cpp) replaces malloc for the whole program,
# so it is left out of sanitizer builds, where ASan owns malloc; the runtime's zero-allocation
# test links it too.
add_library(aam_alloc_counter OBJECT bench/alloc_counter.cpp)
target_include_directories(aam_alloc_counter PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/bench)

add_executable(aam-bench aam_bench.cpp)
target_link_libraries(aam-bench PRIVATE aam_runtime)
if(NOT AAM_SANITIZE)
  target_link_libraries(aam-bench PRIVATE aam_alloc_counter)
  target_compile_definitions(aam-bench PRIVATE AAM_BENCH_COUNT_ALLOCATIONS)
endif()
if(AAM_BUILD_DESKTOP)
  target_sources(aam-bench PRIVATE bench/opencv_baseline.cpp)
  target_include_directories(aam-bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/bench)
  target_link_libraries(aam-bench PRIVATE aam_export)
  target_compile_definitions(aam-bench PRIVATE AAM_BENCH_FLOAT AAM_DATA_DIR="${AAM_DATA_DIR}")
endif()
