# aam-bench: runtime speed (and, on the desktop, the float reference renderer in the same process).
add_executable(aam-bench aam_bench.cpp)
target_link_libraries(aam-bench PRIVATE aam_runtime)
if(AAM_BUILD_DESKTOP)
  target_link_libraries(aam-bench PRIVATE aam_export)
  target_compile_definitions(aam-bench PRIVATE AAM_BENCH_FLOAT AAM_DATA_DIR="${AAM_DATA_DIR}")
endif()
