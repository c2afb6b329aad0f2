// `aam annotate`'s web server: the page's own files and a small JSON API over one folder of
// photos (docs/annotate.md lists the routes). Bound to 127.0.0.1 unless told otherwise.
#pragma once

#include "landmark_template.h"

#include <cstddef>
#include <filesystem>
#include <memory>
#include <string>

namespace aam::annotate {

struct ServerOptions {
    std::filesystem::path dir;          // the photos
    LandmarkTemplate landmark_template;
    std::string start_shape_source = "template";  // or "model FILE": where mean_shape came from
    std::filesystem::path web_dir;      // index.html, annotate.css, annotate.js
    std::string host = "127.0.0.1";
    int port = 0;                       // 0: any free port
    std::size_t max_body_bytes = 64 * 1024;
    // Proposals (docs/annotate.md): a model file fitted to each photo, or, without one, a model
    // of the folder's marked photos, trained once `bootstrap` are marked and after every save.
    std::string model_path;
    int bootstrap = 5;
    // The generic landmarker's predictor (ibug68 without a model file): empty for
    // $AAM_LANDMARKS_MODEL or Debian's libdlib-data file.
    std::string landmarks_model;
};

class AnnotateServer {
public:
    // Reads the page files and opens the folder; throws aam::Error naming what is missing.
    explicit AnnotateServer(ServerOptions options);
    ~AnnotateServer();
    AnnotateServer(const AnnotateServer&) = delete;
    AnnotateServer& operator=(const AnnotateServer&) = delete;

    // Binds the socket and returns the port; throws aam::Error when it cannot.
    int bind();
    // Serves until stop() (from another thread); false when it could not serve. bind() first.
    bool run();
    void stop();
    // True once run() accepts connections.
    bool running() const;
    // Blocks until no model is being trained or waits to be (tests, the goal benchmark).
    void waitForTraining() const;

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

// Where the page files are: $AAM_ANNOTATE_WEB if set, else share/aam/annotate beside the
// installed program (`exe`/../share/aam/annotate), else the source tree the program was built
// from. Throws aam::Error when none holds index.html.
std::filesystem::path findWebDir(const std::filesystem::path& exe);

}  // namespace aam::annotate
