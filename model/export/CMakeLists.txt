# aam_export: float AamModel -> quantized .aamq bytes (docs/aamq-format.md), and the
# quantization-error report (PSNR of the runtime's renders against the float renderer's).
add_library(aam_export STATIC aamq_writer.cpp exporter.cpp)
target_include_directories(aam_export PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(aam_export PUBLIC aam_model aam_runtime PRIVATE aam_runtime_host aam_pose3d)
