# Finds OpenCV core, imgproc and imgcodecs and provides the INTERFACE targets
#   aam::opencv_core      core + imgproc
#   aam::opencv_codecs    core + imgproc + imgcodecs (desktop tools only)
# Debian 12 ships OpenCVConfig.cmake only with the full libopencv-dev (about 670 MB), so when it
# is absent we locate the three -dev parts directly.
find_package(OpenCV QUIET COMPONENTS core imgproc imgcodecs)
if(OpenCV_FOUND)
  set(_aam_cv_inc ${OpenCV_INCLUDE_DIRS})
  set(_aam_cv_core opencv_core opencv_imgproc)
  set(_aam_cv_codecs opencv_imgcodecs)
  set(OpenCVParts_FOUND TRUE)
else()
  find_path(OpenCVParts_INCLUDE_DIR opencv2/core.hpp PATH_SUFFIXES opencv4)
  find_library(OpenCVParts_CORE opencv_core)
  find_library(OpenCVParts_IMGPROC opencv_imgproc)
  find_library(OpenCVParts_IMGCODECS opencv_imgcodecs)
  include(FindPackageHandleStandardArgs)
  find_package_handle_standard_args(OpenCVParts REQUIRED_VARS
    OpenCVParts_INCLUDE_DIR OpenCVParts_CORE OpenCVParts_IMGPROC OpenCVParts_IMGCODECS)
  set(_aam_cv_inc ${OpenCVParts_INCLUDE_DIR})
  set(_aam_cv_core ${OpenCVParts_CORE} ${OpenCVParts_IMGPROC})
  set(_aam_cv_codecs ${OpenCVParts_IMGCODECS})
endif()
if(OpenCVParts_FOUND AND NOT TARGET aam::opencv_core)
  add_library(aam::opencv_core INTERFACE IMPORTED)
  set_target_properties(aam::opencv_core PROPERTIES
    INTERFACE_INCLUDE_DIRECTORIES "${_aam_cv_inc}"
    INTERFACE_LINK_LIBRARIES "${_aam_cv_core}")
  add_library(aam::opencv_codecs INTERFACE IMPORTED)
  set_target_properties(aam::opencv_codecs PROPERTIES
    INTERFACE_LINK_LIBRARIES "aam::opencv_core;${_aam_cv_codecs}")
endif()
