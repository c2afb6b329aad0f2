# aam_fit: finding the model's face in a photo or frame (inverse-compositional alignment,
# coarse to fine, automatic initialisation by the mean face) and measuring fits against marks.
# Desktop only, as the trainer: Eigen, OpenCV core and imgproc. docs/fitting.md.
add_library(aam_fit STATIC fit_model.cpp fitter.cpp detect.cpp evaluation.cpp point_regressor.cpp fit_setup.cpp)
target_include_directories(aam_fit PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(aam_fit PUBLIC aam_model aam_pose3d)
