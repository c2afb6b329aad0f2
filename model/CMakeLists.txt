# The trainer library: landmarks, alignment, meshes, sampling, PCA, the float model, the float
# reference renderer, projection, reports and pictures. Desktop only (Eigen, OpenCV).
# aam_model_core: the float model, landmarks and meshes and their files (.aam, .pts, .asf,
# triangle lists), nothing else of the trainer's. Its own library so that the fuzzers of those
# parsers (tests/fuzz/, the fuzz stages) compile these files and not the whole trainer; they take
# no file of aam_model's, which links it.
set(AAM_MODEL_CORE_SOURCES aam_model.cpp error.cpp file_io.cpp frame_limits.cpp landmarks.cpp mesh.cpp)
list(TRANSFORM AAM_MODEL_CORE_SOURCES PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/)
add_library(aam_model_core STATIC ${AAM_MODEL_CORE_SOURCES})
target_include_directories(aam_model_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# The runtime's CRC-32 is the model files' too (one function for both formats); every file a tool
# writes goes through the programs' one output writer (output/).
target_link_libraries(aam_model_core PUBLIC Eigen3::Eigen aam::opencv_core aam_runtime aam_output_file)

# aam_model: every other file of this folder.
file(GLOB AAM_MODEL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(REMOVE_ITEM AAM_MODEL_SOURCES ${AAM_MODEL_CORE_SOURCES})
add_library(aam_model STATIC ${AAM_MODEL_SOURCES})
target_include_directories(aam_model PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(aam_model PUBLIC aam_model_core Eigen3::Eigen aam::opencv_codecs nlohmann_json::nlohmann_json
  aam_runtime aam_output_file)
# Eigen runs its matrix products (the PCA's Gram matrix) on every core with OpenMP. On the core
# library too (and through it on aam_model), so its files keep the flags they had in aam_model.
find_package(OpenMP)
if(OpenMP_CXX_FOUND)
  target_link_libraries(aam_model_core PUBLIC OpenMP::OpenMP_CXX)
endif()

# Sub-libraries of the desktop tools (e.g. the model exporter, the annotator), each in a folder
# with its own CMakeLists.txt.
file(GLOB _aam_model_parts LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(part ${_aam_model_parts})
  if(IS_DIRECTORY ${part} AND EXISTS ${part}/CMakeLists.txt)
    add_subdirectory(${part})
  endif()
endforeach()
