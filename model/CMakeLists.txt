# The trainer library: landmarks, alignment, meshes, sampling, PCA, the float model, the float
# reference renderer, projection, reports and pictures. Desktop only (Eigen, OpenCV).
file(GLOB AAM_MODEL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(aam_model STATIC ${AAM_MODEL_SOURCES})
target_include_directories(aam_model PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# The runtime's CRC-32 is the model files' too (one function for both formats); every file a tool
# writes goes through the programs' one output writer (output/).
target_link_libraries(aam_model PUBLIC Eigen3::Eigen aam::opencv_codecs nlohmann_json::nlohmann_json aam_runtime aam_output_file)
# Eigen runs its matrix products (the PCA's Gram matrix) on every core with OpenMP.
find_package(OpenMP)
if(OpenMP_CXX_FOUND)
  target_link_libraries(aam_model PUBLIC OpenMP::OpenMP_CXX)
endif()

# Sub-libraries of the desktop tools (e.g. the model exporter, the annotator), each in a folder
# with its own CMakeLists.txt.
file(GLOB _aam_model_parts LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(part ${_aam_model_parts})
  if(IS_DIRECTORY ${part} AND EXISTS ${part}/CMakeLists.txt)
    add_subdirectory(${part})
  endif()
endforeach()
