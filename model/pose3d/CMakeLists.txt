# aam_pose3d: a 3D shape for the 2D model, recovered from the 2D landmarks of many frames
# (non-rigid structure from motion under weak perspective), and head pose as angles
# (docs/pose3d.md). Desktop only: Eigen.
add_library(aam_pose3d STATIC shape3d.cpp)
target_include_directories(aam_pose3d PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(aam_pose3d PUBLIC aam_model)
