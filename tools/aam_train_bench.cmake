# aam-train-bench: training time at scale (1,000 photos of 40,000 pixels by default).
if(AAM_BUILD_DESKTOP)
  add_executable(aam-train-bench aam_train_bench.cpp)
  target_link_libraries(aam-train-bench PRIVATE aam_model CLI11::CLI11)
  target_compile_definitions(aam-train-bench PRIVATE AAM_DATA_DIR="${AAM_DATA_DIR}")
endif()
