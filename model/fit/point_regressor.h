// A cascade of linear regressions from how the photo looks around each point to where the
// points should move (supervised descent: Xiong and De la Torre, CVPR 2013), trained on the
// person's marked photos. It refines a fit point by point: the AAM fit lands on the shapes the
// model can make, which a few photos span only roughly (docs/fitting.md), while the regression
// learns from the marks themselves where each point sits on the skin around it. docs/fitting.md
// ("Refining points by regression") gives the figures.
#pragma once

#include "landmarks.h"

#include <opencv2/core.hpp>

#include <cstdint>
#include <vector>

namespace aam::fit {

// Chosen on the annotator's goal test (tests/annotate/annotate_goal_test.cpp) and on the
// bundled man's photos left out one at a time; docs/fitting.md gives the figures.
struct PointRegressorOptions {
    // Sample spacing of each stage in frame pixels (about photo pixels: the frame has the marks'
    // mean size): coarse first, to reach points a few pixels off, fine last.
    std::vector<double> spacing = {4, 3, 2, 1.5};
    int half_grid = 3;       // a point's samples: (2 half_grid + 1)^2 around it
    bool gradients = true;   // the samples' gradients (x and y) rather than their values
    // The first stages move all points from all points' samples (a move of the whole face is
    // seen everywhere); from `local_from` on each point moves by its own samples alone, which
    // needs far fewer weights than a few photos could fit for all points at once.
    int local_from = 2;
    double ridge = 3;        // regularisation of the whole-face stages, times the mean feature energy
    double local_ridge = 3;  // of the point-by-point stages, likewise
    // Training starts: each marked shape moved as a fit lands off, this many times a photo.
    int starts_per_photo = 20;
    double start_shift_px = 2;     // translation, standard deviation
    double start_scale = 0.02;     // relative scale
    double start_rotation = 0.03;  // radians
    double start_mode_sd = 1.0;    // along the marks' own modes of variation, in their sd
    double start_point_px = 3;     // each point independently
    std::uint32_t seed = 1;
};

struct PointRegressor {
    Shape frame;  // the marks' mean shape, centred, at their mean size: features are read in it
    int half_grid = 3;
    bool gradients = false;
    struct Stage {
        double spacing = 1;
        Eigen::RowVectorXf feature_mean;
        Eigen::MatrixXf weights;  // features -> frame moves (2 n)
        Eigen::RowVectorXf move_mean;
    };
    std::vector<Stage> stages;
    bool empty() const { return stages.empty(); }
    int pointCount() const { return int(frame.size() / 2); }
};

// `greys`: CV_8UC1, one for each shape of `marks` (photo pixels); at least two. Throws
// aam::Error on mismatched input.
PointRegressor trainPointRegressor(const std::vector<cv::Mat>& greys, const std::vector<Shape>& marks,
                                   const PointRegressorOptions& options = {});

// `start` (photo pixels) moved by every stage; `grey` CV_8UC1.
Shape applyPointRegressor(const PointRegressor& regressor, const cv::Mat& grey, const Shape& start);

}  // namespace aam::fit
