// Fitting a model to a photo: inverse-compositional alignment of the piecewise-affine warp,
// coarse to fine, with the project-out or the simultaneous solver (docs/fitting.md).
#pragma once

#include "fit_model.h"
#include "procrustes.h"
#include "projection.h"

#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace aam::fit {

enum class Solver {
    ProjectOut,    // appearance projected out of the steepest-descent images: fast
    Simultaneous,  // appearance solved with the shape every iteration: for photos far from the mean
};
Solver parseSolver(const std::string& name);  // "project-out" | "simultaneous"
const char* solverName(Solver solver);

// The photo as fitting reads it: its fit channels in float, halved level by level (cv::pyrDown:
// pixel i of a level is pixel 2i of the one below).
struct ImagePyramid {
    std::vector<cv::Mat> levels;  // CV_32FC1 or CV_32FC3, full size first
    int width() const { return levels.empty() ? 0 : levels[0].cols; }
    int height() const { return levels.empty() ? 0 : levels[0].rows; }
};
// `photo` is 8-bit with the model's channel count (grey, or RGB for a colour model). Throws
// aam::Error (naming `what`) for an empty photo or one of another channel count.
ImagePyramid buildPyramid(const FitModel& fm, const cv::Mat& photo, const std::string& what = "the photo");

struct FitOptions {
    Solver solver = Solver::ProjectOut;
    int first_level = 0;                       // index into FitModel::levels to start at (0 coarsest)
    int last_level = -1;                       // and to end at (-1: the finest)
    std::vector<int> max_iterations{30, 20, 10};  // per level, coarsest first (the last repeats)
    double tolerance_px = 0.05;                // a level ends when no point moves further (photo px)
    // Weight of the shape prior against the image (0: plain Gauss-Newton, modes held to 3 sd only).
    double prior_weight = 1.0;
    // Lost when the final residual is beyond this: the model then explains less than 88% of the
    // texture's variance where the face should be. Measured on the bundled man (docs/fitting.md):
    // held-out photos of him end at 0.13-0.17, other people and backgrounds at 0.67 and beyond.
    double lost_residual = 0.35;
    // The 2D+3D constraint (Xiao, Baker, Matthews and Kanade, CVPR 2004), for a model with a 3D
    // shape (aam train --3d; ignored without one): each iteration, the 3D view that best projects
    // the shape onto the current points, and a Gaussian pull of the 2D shape towards that
    // projection, weighted like the shape prior (by the error's variance): the weight is
    // 1 / sd^2, sd the departure from the projection (reference-frame pixels, a coordinate) that
    // costs as much as one sd of a shape mode. 0: off. docs/fitting.md, docs/pose3d.md.
    double shape3d_weight = 0;
};

// Where the time of a fit went (milliseconds).
struct FitTimes {
    double pyramid = 0, warp = 0, error = 0, solve = 0, update = 0, total = 0;
    double shape3d = 0;  // of solve: fitting the 3D view and projecting it (the 2D+3D constraint)
};

struct FitResult {
    Shape points;            // photo pixels, the model's points
    // RMS of the final error image (the texture at zero mean and unit variance) with the
    // appearance taken out: the square root of the share of its variance the model leaves.
    double residual = 0;
    int iterations = 0;      // over every level
    bool settled = false;    // the last level's update fell below the tolerance
    bool converged = false;  // the verdict: a face of the model was found (residual not lost)
    // With the 2D+3D constraint: RMS distance (photo pixels) of the final points from the 3D
    // shape's projection fitted to them (-1 when the constraint was off).
    double shape3d_rms_px = -1;
    std::string reason;      // why it was judged lost (empty when converged)
    FitTimes times;
};

// Whether every point lies within the photo or its own size around it (the annotator's rule for
// starts too): a start farther off is no start for this photo, only borders would be read.
bool withinStartReach(const Shape& points, int width, int height);

// Fits from a starting shape (photo pixels). A start with a coordinate that is not a number
// throws; one beyond withinStartReach is judged lost at once.
FitResult fitFrom(const FitModel& fm, const ImagePyramid& pyramid, const Shape& start, const FitOptions& options = {});

// The photo read at a level's reference pixels through the warp onto `points` (photo pixels),
// as the error image is made of it: raw values, before normalisation.
VecF warpToReference(const FitModel& fm, std::size_t level, const ImagePyramid& pyramid, const Shape& points);

// The nearest shape the model can make: aligned to the reference frame, projected onto the
// shape modes (each held within 3 sd), placed back. Every fit ends on such a shape.
Shape nearestModelShape(const FitModel& fm, const Shape& points);

// A shape with its bounding box placed on a box (no rotation; the scale the mean of the width
// and height ratios); meanShapeInBox does it with the model's mean shape, the usual start.
Shape placeInBox(const Shape& shape, const cv::Rect2d& box);
Shape meanShapeInBox(const AamModel& model, const cv::Rect2d& box);

// The model's parameters for a fitted shape in a photo (as `aam project` computes them from
// marks): the pose (photo -> reference frame), shape, texture and appearance parameters.
// A photo that does not correlate with the face (a lost fit) gets the mean texture.
using FittedParams = FaceParams;
FittedParams paramsFor(const AamModel& model, const cv::Mat& photo, const Shape& points);

}  // namespace aam::fit
