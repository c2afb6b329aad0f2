# aam_build: a person's model from a video with no marks (`aam build`, docs/build.md): dlib's
# generic face detector and 68-point landmarker for the first marks, the choice of frames and the
# refinement by the person's own model. Desktop only; the runtime and the board never need dlib.
find_package(PkgConfig REQUIRED)
pkg_check_modules(AAM_DLIB REQUIRED dlib-1)
add_library(aam_build STATIC generic_landmarker.cpp ibug68.cpp frame_analyser.cpp frame_choice.cpp refinement.cpp)
target_include_directories(aam_build PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# dlib.pc lists BLAS, LAPACK, libpng and libjpeg as bare file paths (its "other" flags): as an
# imported target they would land before the objects on the link line, where they count for nothing.
target_include_directories(aam_build PRIVATE ${AAM_DLIB_INCLUDE_DIRS})
target_link_libraries(aam_build PUBLIC aam_fit PRIVATE ${AAM_DLIB_LINK_LIBRARIES} ${AAM_DLIB_LDFLAGS_OTHER})
