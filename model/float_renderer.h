// The float reference renderer: shape and texture from c, photometric de-normalisation and a
// piecewise-affine warp with bilinear sampling into an output image. The device runtime
// (runtime/) renders the same picture in fixed point and is checked against this one.
#pragma once

#include "aam_model.h"
#include "procrustes.h"

#include <opencv2/core.hpp>

namespace aam {

// Where the face goes in the output: a point p of the reference frame lands at
//   scale * R(rotation) * (p - anchor) + (tx, ty)
// where anchor is the centre of the mean shape's bounding box in the reference frame.
struct Pose {
    double scale = 1.0;
    double rotation = 0.0;  // radians, counter-clockwise on screen
    double tx = 0.0, ty = 0.0;
};

// The default placement: the mean shape's bounding box scaled to fill the frame less a margin
// of `margin` (share of the smaller side) on every side, centred. The runtime uses the same rule.
constexpr double kDefaultMargin = 0.05;
// The point every pose turns about: the centre of the mean shape's bounding box in the reference
// frame. The exporter writes it into the .aamq, so the runtime turns about the same point.
struct PoseAnchor {
    double x = 0, y = 0;
};
PoseAnchor poseAnchor(const AamModel& model);

// The pose that draws the reference frame where `placed` (reference -> image: x = a u - b v + tx,
// y = b u + a v + ty) puts it, as the runtime draws it (turned about the anchor).
Pose poseOfPlacement(const Similarity& placed, const PoseAnchor& anchor);

Pose defaultPose(const AamModel& model, int width, int height, double margin = kDefaultMargin);

// How each pixel of the reference frame gets its texture: from up to three sample points with
// weights (dense sampling: the one sample at that pixel, weight 1; subdivision: the corners of
// the subdivided triangle holding the pixel, barycentric weights). Pixels just outside the mesh
// (up to kBorderFill pixels) copy the sources of the nearest inside pixel, so that bilinear
// sampling at the mesh border does not pull in undefined texture. Pixels not listed are unused.
constexpr int kBorderFill = 2;
struct ReferencePixel {
    int x = 0, y = 0;
    std::array<int, 3> sample{0, 0, 0};
    std::array<double, 3> weight{1, 0, 0};
};
std::vector<ReferencePixel> referenceRaster(const AamModel& model);

// Reference-frame texture image (CV_32FC1 or CV_32FC3, RGB, grey levels 0..255 after
// de-normalisation) for a normalised texture vector; pixels around the mesh are filled from the
// nearest inside pixel (referenceRaster) so bilinear sampling at the border does not pull in black.
cv::Mat referenceImage(const AamModel& model, const Vec& texture_normalised, double alpha, double beta);

// Where a reference-frame shape lands in the output under a pose.
Shape placeShape(const AamModel& model, const Shape& reference_shape, const Pose& pose);

// c with every value clamped to +-limit_sd standard deviations of its mode; NaN and infinite
// values become 0 (the mean). Throws when c has the wrong length.
constexpr double kClampSd = 3.0;
Vec clampParams(const AamModel& model, const Vec& c, double limit_sd = kClampSd);

// Renders a reference-frame shape and a normalised texture (de-normalised with the model's alpha
// and beta) placed by a pose; renderFloat is this for shapeFor(c), textureFor(c).
cv::Mat renderShapeTexture(const AamModel& model, const Shape& reference_shape, const Vec& texture_normalised,
                           const Pose& pose, int width, int height, const cv::Scalar& background = cv::Scalar::all(0));

// Renders c (clamped to +-3 sd, NaN as 0) into a width x height image (CV_8UC1 grey or CV_8UC3
// RGB) on `background`.
// Pixels are covered by a triangle when their centre (integer coordinates) lies inside it, with
// a top-left rule on shared edges: no cracks, no pixel drawn twice.
cv::Mat renderFloat(const AamModel& model, const Vec& c, const Pose& pose, int width, int height,
                    const cv::Scalar& background = cv::Scalar::all(0));

// Warps a reference-frame image onto `shape` (pixel coordinates of `out`), writing only the
// covered pixels; returns the coverage mask (CV_8UC1, 255 where drawn).
cv::Mat warpReferenceToShape(const AamModel& model, const cv::Mat& reference, const Shape& shape, cv::Mat& out);

// The same warp for the mesh triangles `order` lists (indices into frame.triangles), drawn in
// that order: where two overlap (a turned 3D shape), the later one is seen. Writes into `mask`
// (CV_8UC1, out's size) 255 where drawn.
void warpReferenceTriangles(const AamModel& model, const cv::Mat& reference, const Shape& shape,
                            const std::vector<int>& order, cv::Mat& out, cv::Mat& mask);

}  // namespace aam
