# Trainer tests: real photos of the bundled sets (data/).
if(AAM_BUILD_DESKTOP)
  add_library(aam_model_test_support STATIC model/test_support.cpp)
  target_link_libraries(aam_model_test_support PUBLIC aam_model)
  aam_add_test(aam_model_tests
    SOURCES model/landmarks_test.cpp model/geometry_test.cpp model/model_test.cpp model/model_file_test.cpp model/degenerate_set_test.cpp model/params_test.cpp
    LIBS aam_model_test_support)
  target_compile_definitions(aam_model_test_support PRIVATE AAM_DATA_DIR="${AAM_DATA_DIR}")
endif()

# The command line: exit codes and messages on real data and on bad input.
if(AAM_BUILD_DESKTOP)
  set(_cli ${CMAKE_CURRENT_SOURCE_DIR}/model/cli_test.sh)
  add_test(NAME "aam command line: train, inspect, project, evaluate, render, expression and bad input"
           COMMAND bash ${_cli} $<TARGET_FILE:aam> ${AAM_DATA_DIR})
endif()

# What is handed over by mistake (an .aamq, a folder, a huge photo, a far start...): clear refusals.
if(AAM_BUILD_DESKTOP AND TARGET aam-play)
  add_test(NAME "aam and aam-play refuse what is no model, photo or start clearly, and inspect an exported model"
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/model/model_input_cli_test.sh $<TARGET_FILE:aam> $<TARGET_FILE:aam-play>
                   ${AAM_DATA_DIR})
endif()

# aam-play end to end against the float renderer (needs the trainer, the exporter and the player).
if(AAM_BUILD_DESKTOP AND TARGET aam-play)
  aam_add_test(aam_play_e2e_tests SOURCES model/play_e2e_test.cpp LIBS aam_model_test_support LABELS desktop)
  target_compile_definitions(aam_play_e2e_tests PRIVATE AAM_TOOL="$<TARGET_FILE:aam>" AAM_PLAY_TOOL="$<TARGET_FILE:aam-play>")
  add_dependencies(aam_play_e2e_tests aam aam-play)
endif()

# The 3D shape from 2D views (model/pose3d): synthetic ground truth made from a real face's marks;
# the 3D shape in the model file and its turntable, on franck's marked frames.
if(AAM_BUILD_DESKTOP AND TARGET aam_pose3d)
  aam_add_test(aam_pose3d_tests SOURCES model/shape3d_test.cpp model/model3d_test.cpp model/head_pose_test.cpp
               LIBS aam_pose3d aam_export aam_runtime_host aam_model_test_support)
  target_compile_definitions(aam_pose3d_tests PRIVATE AAM_DATA_DIR="${AAM_DATA_DIR}"
                             AAM_TEST_FIXTURES="${CMAKE_CURRENT_SOURCE_DIR}/model/fixtures")
endif()
if(AAM_BUILD_DESKTOP AND TARGET aam-track)
  add_test(NAME "aam shape3d and aam train --3d: a 3D shape and head pose from a tracked clip, kept in the model and drawn, broken landmark files refused"
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/model/shape3d_cli_test.sh $<TARGET_FILE:aam> $<TARGET_FILE:aam-track>
                   ${AAM_DATA_DIR})
endif()
