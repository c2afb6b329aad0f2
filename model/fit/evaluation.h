// Measuring fits against marks: the perturbed-box protocol, point errors in pixels and
// normalised by the eye distance, and the cumulative error distribution (plot and CSV).
#pragma once

#include "dataset.h"
#include "fitter.h"
#include "landmarks.h"
#include "point_regressor.h"

#include <opencv2/core.hpp>
#include <functional>
#include <random>
#include <string>
#include <vector>

namespace aam::fit {

// The ground truth's box, its centre moved by up to `shift` of the box size in x and y, its size
// scaled by up to `scale`, rotated by up to `degrees`: uniform draws (the usual protocol).
struct Perturbation {
    double shift = 0.05, scale = 0.05, degrees = 5;
};
Perturbation parsePerturbation(const std::string& text);  // "SHIFT,SCALE,DEGREES"

// A start for fitting: the model's mean shape (`mean`, any frame) placed in the ground truth's
// box, then moved, scaled and rotated by one draw of the perturbation.
Shape perturbedStart(const Shape& mean, const Shape& truth, const Perturbation& p, std::mt19937& rng);

// Mean distance between corresponding points (pixels).
double meanPointError(const Shape& a, const Shape& b);

// Which points are the eyes, to normalise errors by the distance of the eye centres.
struct EyeGroups {
    std::vector<int> first, second;
};
// "A-B,C-D" (0-based, inclusive), checked against the point count.
EyeGroups parseEyeGroups(const std::string& text, int point_count);
// The built-in schemes' eyes by point count (58: the Cootes set's 10-17 and 18-25; 68: iBUG's
// 36-41 and 42-47); throws for other counts (give them with --eyes).
EyeGroups defaultEyeGroups(int point_count);
double eyeDistance(const Shape& truth, const EyeGroups& eyes);

// The cumulative error distribution: for each error, the share of fits at or below it.
// The CSV has one row per fit, sorted; the plot (RGB) marks `threshold` with a line.
std::string cedCsv(std::vector<double> errors);
cv::Mat cedPlot(std::vector<double> errors, double threshold, const std::string& title, int width = 640,
                int height = 420);

// Fitting every annotated photo of a set and comparing with its marks.
struct EvaluationProtocol {
    enum class Start {
        Box,       // the marks' box, perturbed (the usual protocol)
        Automatic, // found by the mean face
        Tracking,  // the previous frame's result: a converged fit from the marks' box, moved by the
                   // perturbation, fitted at the finest level only
    };
    Start start = Start::Box;
    Perturbation perturb{0, 0, 0};
    int trials = 1;          // per photo (Automatic: always 1, it draws nothing)
    unsigned seed = 42;
    EyeGroups eyes;
    FitOptions options;
    // When set, each fit's points are refined by it before they are measured (and its time
    // counted in the fit's): docs/fitting.md, "Refining points by regression".
    const PointRegressor* regressor = nullptr;
};

struct FitTrial {
    std::string image;
    int trial = 0;
    double error_px = 0, error_normalised = 0;
    double model_limit_px = 0;  // the marks' own distance to the nearest shape the model makes
    // The same for the model's 3D shape: the marks' distance to its nearest weak-perspective
    // projection (docs/pose3d.md); -1 for a model without one.
    double shape3d_limit_px = -1;
    // The marks mirrored left-right (renumbered by the 3D shape's point pairs) must turn and roll
    // the other way: |yaw + mirrored yaw| and the same for roll of the nearest projections, in
    // degrees; a check of the 3D shape's face frame that needs no truth (-1 without a 3D shape).
    double mirror_yaw_deg = -1, mirror_roll_deg = -1;
    double milliseconds = 0;    // pyramid and fit (and, automatic, the search)
    double residual = 0;
    int iterations = 0;
    bool converged = false;     // the fitter's verdict
};

struct Evaluation {
    std::vector<FitTrial> fits;
    FitTimes steps;  // summed over fits
    double meanErrorPx() const;
    double meanErrorNormalised() const;
    double meanModelLimitPx() const;
    double meanShape3dLimitPx() const;  // -1 without a 3D shape
    double meanMirrorYawDeg() const;    // -1 without a 3D shape
    double meanMirrorRollDeg() const;   // -1 without a 3D shape
    double shareWithin(double normalised_error) const;  // "converged" in the protocol's sense
    double shareJudgedConverged() const;
    double medianMs() const;
    double worstMs() const;
    double medianResidual() const;
    double worstResidual() const;
    std::vector<double> normalisedErrors() const;
};

// `progress` (optional) is called after each photo with (done, total).
Evaluation evaluateFits(const FitModel& fm, const std::vector<AnnotatedImage>& set, const EvaluationProtocol& protocol,
                        const std::function<void(int, int)>& progress = {});

}  // namespace aam::fit
