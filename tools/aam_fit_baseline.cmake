# aam-fit-baseline: OpenCV contrib's FacemarkAAM on our fitting protocol, to compare with
# `aam evaluate --fit` (tools/bench/facemark_baseline.cpp). Optional: built only when the
# opencv_face module is installed (Debian 12: libopencv-contrib-dev), silently skipped otherwise.
# Looked up directly because Debian 12 ships OpenCVConfig.cmake only with the full libopencv-dev
# (cmake/FindOpenCVParts.cmake). A benchmark run by hand: not part of the tests or the install.
if(AAM_BUILD_DESKTOP AND TARGET aam_fit)
  find_path(AAM_OPENCV_FACE_INCLUDE_DIR opencv2/face/facemarkAAM.hpp PATH_SUFFIXES opencv4)
  find_library(AAM_OPENCV_FACE_LIBRARY opencv_face)
  mark_as_advanced(AAM_OPENCV_FACE_INCLUDE_DIR AAM_OPENCV_FACE_LIBRARY)
  if(AAM_OPENCV_FACE_INCLUDE_DIR AND AAM_OPENCV_FACE_LIBRARY)
    add_executable(aam-fit-baseline bench/facemark_baseline.cpp)
    target_include_directories(aam-fit-baseline PRIVATE ${AAM_OPENCV_FACE_INCLUDE_DIR})
    target_link_libraries(aam-fit-baseline PRIVATE aam_fit ${AAM_OPENCV_FACE_LIBRARY} CLI11::CLI11)
    target_compile_definitions(aam-fit-baseline PRIVATE AAM_DATA_DIR="${AAM_DATA_DIR}")
  endif()
endif()
