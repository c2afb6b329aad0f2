# aam_pose3d: a 3D shape for the 2D model, recovered from the 2D landmarks of many frames
# (non-rigid structure from motion under weak perspective), and head pose as angles; the 3D shape
# a model file keeps (aam train --3d) and its pictures, a turntable of the avatar among them
# (docs/pose3d.md). Desktop only: Eigen, OpenCV.
add_library(aam_pose3d STATIC shape3d.cpp model3d.cpp sheets3d.cpp head_depth.cpp expression_apart.cpp)
target_include_directories(aam_pose3d PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(aam_pose3d PUBLIC aam_model)
