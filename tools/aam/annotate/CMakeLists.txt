# aam_annotate: the landmark annotator behind `aam annotate` (a local web page served with
# cpp-httplib). The page itself (web/) is plain HTML, CSS and JavaScript, installed with the
# program to share/aam/annotate; a build-tree program finds it in the source tree.
find_package(PkgConfig REQUIRED)
pkg_check_modules(CPP_HTTPLIB REQUIRED IMPORTED_TARGET GLOBAL cpp-httplib)
find_package(Threads REQUIRED)

add_library(aam_annotate STATIC
  annotate_server.cpp
  builtin_templates.cpp
  guarded_http_server.cpp
  image_folder.cpp
  landmark_template.cpp
  points_json.cpp
  proposer.cpp
  shape_check.cpp)
target_include_directories(aam_annotate PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# aam_build: dlib's generic landmarks, the first proposals of an ibug68 folder (issue 20).
target_link_libraries(aam_annotate PUBLIC aam_model aam_fit nlohmann_json::nlohmann_json
  PRIVATE aam_build PkgConfig::CPP_HTTPLIB Threads::Threads)
target_compile_definitions(aam_annotate PRIVATE
  AAM_ANNOTATE_SOURCE_WEB_DIR="${CMAKE_CURRENT_SOURCE_DIR}/web")


# Tests reach the server through cpp-httplib's client: PkgConfig::CPP_HTTPLIB (GLOBAL).
install(FILES web/index.html web/annotate.css web/annotate.js DESTINATION share/aam/annotate)
