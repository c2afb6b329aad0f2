// Proposals for the annotator: the current model fitted to a photo, and "train as you go", a
// model of the folder's marked photos trained on a worker thread and replaced after each save.
// docs/annotate.md ("Proposed points").
#pragma once

#include "aam_model.h"
#include "dataset.h"
#include "fitter.h"
#include "point_regressor.h"
#include "trainer.h"

#include <condition_variable>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

namespace aam::build {
class GenericLandmarker;
}

namespace aam::annotate {

// A model ready to fit, with where it came from.
struct ProposalModel {
    AamModel model;
    fit::FitModel fit;   // points into `model`: the struct is never copied or moved
    int photos = 0;      // how many marked photos it was trained on (0: a model file)
    std::string source;  // "trained on N marked photos" or "model FILE"
    double train_ms = 0;
};

// How a fit starts.
struct ProposalStart {
    enum class Kind { Automatic, Box, Points } kind = Kind::Automatic;
    cv::Rect2d box;        // Box: photo pixels
    Shape points;          // Points: photo pixels (the previous photo's, or the page's own)
    std::vector<int> fixed;  // Points: indices the person placed, held where they are
    // Points with none fixed, taken from another photo (the one a photo opens from): that face
    // may sit elsewhere in this photo (a head that moved between video frames), so the
    // automatic initialisation is fitted too and the better fit kept: a converged one before
    // one that is not, then the lower residual.
    bool or_automatic = false;
};

struct Proposal {
    Shape points;
    double residual = 0;
    bool converged = false;
    bool good = false;       // converged and residual <= ProposerOptions::good_residual
    int iterations = 0;
    double milliseconds = 0;  // reading the photo, the pyramid and the fit
    int model_photos = 0;
    std::string model_source;
    bool regressed = false;   // moved by the point regressor of the marked photos
    bool automatic = false;   // or_automatic: the automatic fit was kept over the given start's
};

struct ProposerOptions {
    // A residual the bundled man's held-out photos stay under with a model of a few of his
    // photos (docs/annotate.md gives the measured values); above it the page says "uncertain".
    double good_residual = 0.25;
    fit::FitOptions fit;
    TrainOptions train;  // the trainer's defaults, as `aam train` uses them
    bool regress = true;  // refine the fit by a regression trained on the marked photos
    fit::PointRegressorOptions regressor;
};

// The nearest model shape to `points` (NaN for a point with no value), a point in `fixed`
// counting `fixed_weight` times more than the others (weighted pose and modes, alternately).
// The fixed points are then set exactly. A fit with fixed points (Proposer::propose) starts
// from this shape with the fixed points dominating, fits, and solves once more with them
// weighted moderately, so that the fit's other points still count.
// `fixed_weight`: how many times a fixed point counts more than another.
Shape shapeThroughFixed(const AamModel& model, const Shape& points, const std::vector<int>& fixed, double fixed_weight);

class Proposer {
public:
    explicit Proposer(ProposerOptions options = {});
    ~Proposer();
    Proposer(const Proposer&) = delete;
    Proposer& operator=(const Proposer&) = delete;

    // A model file (`--model`): used for every proposal, never retrained (train() then only
    // trains the point regressor of the marked photos).
    void useModelFile(const std::string& path);

    // Asks the worker to train on these marked photos (image_path and landmark_path set; the
    // worker reads them, leaving out any it cannot); a request made while training waits and
    // only the newest is trained next. Never blocks on training.
    void train(std::vector<AnnotatedImage> marked);

    // The model proposals come from now (null before the first is ready).
    std::shared_ptr<const ProposalModel> current() const;

    struct Status {
        int photos = 0;          // the current model's training photos (0: none, or a file)
        bool has_model = false;
        bool training = false;   // a training runs or waits
        int trainings = 0;       // models trained so far
        std::string source, error;  // error: why the last training failed
        double last_train_ms = 0;
    };
    Status status() const;

    // Throws aam::Error when there is no model yet or the photo cannot be read.
    Proposal propose(const std::string& photo_path, const ProposalStart& start) const;

    // Blocks until no training runs or waits (for tests and the goal benchmark).
    void waitIdle() const;

private:
    void work();

    ProposerOptions options_;
    mutable std::mutex mutex_;
    mutable std::condition_variable changed_;
    std::shared_ptr<const ProposalModel> model_;
    std::shared_ptr<const fit::PointRegressor> regressor_;  // of the marked photos (null: fewer than 2)
    std::optional<std::vector<AnnotatedImage>> pending_;
    bool busy_ = false, quit_ = false, from_file_ = false;
    int trainings_ = 0;
    std::string error_;
    std::thread worker_;
};

// The first proposals for an iBUG 68 template before the person's own model exists (issue 20):
// the generic landmarker's points (dlib's detector and shape predictor, model/builder/) for its
// surest face. The predictor (about 100 MB, a second to read) is read on the first proposal, on
// the thread that asks for it, never before; dlib's detector is not thread-safe, so every use
// holds a mutex (the proposals of two tabs at once wait for each other).
class GenericProposer {
public:
    // `predictor_path`: empty for aam::build::defaultLandmarkerModel().
    explicit GenericProposer(std::string predictor_path = {});
    ~GenericProposer();
    GenericProposer(const GenericProposer&) = delete;
    GenericProposer& operator=(const GenericProposer&) = delete;

    // The surest face's 68 points, photo pixels (model_source "generic landmarks (NAME)"), or
    // nothing when no face is found. Throws aam::Error when the photo or the predictor cannot
    // be read (the predictor's failure is kept: it is not read again).
    std::optional<Proposal> propose(const std::string& photo_path);

    // "generic landmarks (dlib ...)" once loaded, else "generic landmarks (dlib)".
    std::string source() const;
    bool loaded() const;

private:
    std::string path_;
    mutable std::mutex mutex_;
    std::unique_ptr<build::GenericLandmarker> landmarker_;
    std::string error_;
};

}  // namespace aam::annotate
