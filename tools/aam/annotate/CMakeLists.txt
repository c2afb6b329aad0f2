# aam_annotate: the landmark annotator behind `aam annotate` (a local web page served with
# cpp-httplib). The page itself (web/) is plain HTML, CSS and JavaScript, installed with the
# program to share/aam/annotate; a build-tree program finds it in the source tree.
find_package(PkgConfig REQUIRED)
pkg_check_modules(CPP_HTTPLIB REQUIRED IMPORTED_TARGET GLOBAL cpp-httplib)
find_package(Threads REQUIRED)

# What the annotator reads from outside (points bodies, landmark templates), on its own so that
# their fuzzer (tests/fuzz/, scripts/ci/32-annotate-fuzz.sh) needs neither the server nor the trainer.
add_library(aam_annotate_formats STATIC
  builtin_templates.cpp
  landmark_template.cpp
  points_json.cpp)
target_include_directories(aam_annotate_formats PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(aam_annotate_formats PUBLIC aam_model_core nlohmann_json::nlohmann_json)

add_library(aam_annotate STATIC
  annotate_server.cpp
  guarded_http_server.cpp
  image_folder.cpp
  proposer.cpp
  shape_check.cpp)
target_include_directories(aam_annotate PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# aam_build: dlib's generic landmarks, the first proposals of an ibug68 folder (issue 20).
target_link_libraries(aam_annotate PUBLIC aam_annotate_formats aam_model aam_fit nlohmann_json::nlohmann_json
  PRIVATE aam_build PkgConfig::CPP_HTTPLIB Threads::Threads)
target_compile_definitions(aam_annotate PRIVATE
  AAM_ANNOTATE_SOURCE_WEB_DIR="${CMAKE_CURRENT_SOURCE_DIR}/web")


# Tests reach the server through cpp-httplib's client: PkgConfig::CPP_HTTPLIB (GLOBAL).
install(FILES web/index.html web/annotate.css web/annotate.js DESTINATION share/aam/annotate)
