# Fitting tests (model/fit/): held-out photos of the bundled man, other people, background; the
# command lines `aam fit` and `aam evaluate --fit` on real photos and on bad input.
if(AAM_BUILD_DESKTOP AND TARGET aam_fit)
  aam_add_test(aam_fit_tests SOURCES model/fit_test.cpp model/point_regressor_test.cpp model/fit_shape3d_test.cpp LIBS aam_model_test_support aam_fit)
  add_test(NAME "aam fit and aam evaluate --fit: photos, points that train, pictures and bad input"
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/model/fit_cli_test.sh $<TARGET_FILE:aam> ${AAM_DATA_DIR})
endif()
