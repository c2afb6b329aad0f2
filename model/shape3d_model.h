// The person's 3D shape as a model file keeps it (aam train --3d; docs/pose3d.md): the mean 3D
// shape and its non-rigid modes in the face's own frame, the left-right point pairs, how the
// 2D model's mean shape is posed against it, and where it came from. Recovered by aam_pose3d
// (model/pose3d/); here only what the file holds, so that the loader needs no 3D code.
//
// Units are the reference frame's pixels: the mean projected with scale 1 at the reference
// rotation, plus the reference offset, lies on the 2D mean shape (frame.mean_shape).
#pragma once

#include <Eigen/Core>
#include <string>
#include <utility>
#include <vector>

namespace aam {

// One set of views the 3D shape was recovered from: the training photos' marks or a tracked
// video's points (aam-track --landmarks-out).
struct Shape3dSource {
    std::string name;    // "training photos" or the landmark file's name
    int views = 0;
    double rms_px = 0;   // its views' reprojection error, reference-frame pixels
};

struct Shape3dModel {
    // The 3D section's own layout version (the file's format version is unchanged: readers
    // skip records they do not ask for, so a 2D-only reader loads a file with 3D).
    static constexpr int kVersion = 1;

    Eigen::Matrix3Xd mean;   // 3 x n; x to the image's right, y down, z away from the camera at yaw 0
    Eigen::MatrixXd modes;   // 3n x K; column k = mode k, point j's x, y, z at rows 3j..3j+2; unit norm
    Eigen::VectorXd mode_sd; // K: sd of each mode's weight over the views, reference-frame pixels
    std::vector<std::pair<int, int>> mirror;  // (i, partner of i) for every point, in order
    // Face frame -> reference frame: the 2D mean shape is about
    // (reference_rotation * mean).topRows(2) + reference_offset.
    Eigen::Matrix3d reference_rotation = Eigen::Matrix3d::Identity();
    Eigen::Vector2d reference_offset = Eigen::Vector2d::Zero();
    double rms_px = 0;          // reprojection over every view, reference-frame pixels
    double rigid_rms_px = 0;    // with the rigid shape alone
    double depth_condition = 0; // singular value 3 over 1 of the views: small = little turn, depth loose
    bool symmetric = false;     // whether the mean was held left-right symmetric
    // The 2D+3D constraint's weight the model's fits take unless told otherwise (aam fit, aam
    // evaluate --fit, aam-track; their --shape3d-weight overrides it): chosen where the model is
    // made, since whether the constraint helps depends on how much of the person the 2D model saw
    // (docs/fitting.md: it helps aam build's many-frame models, not 20 photos'). 0: off.
    double fit_weight = 0;
    // The mirror check over the views (pose3d::mirrorCheck): their mirror images turn and roll
    // the other way within these degrees on average; beyond 3 the face frame is loose. -1: not
    // measured (files written before it).
    double mirror_yaw_deg = -1, mirror_roll_deg = -1;
    // Beyond this the face frame is loose (yaw 0 is not quite where the face looks at the
    // camera): the bound, which views that turn little fail (docs/pose3d.md).
    static constexpr double kLooseMirrorDegrees = 3;
    static constexpr double kMaxFitWeight = 100;
    // c's change per degree of the head's yaw, pitch and roll over the training frames (m x 3,
    // m the appearance modes; pose3d::fitCByAngles), so that the expression is c less the turn:
    // e = c - J (angles - the reference pose's). Empty: not learnt (files written before it).
    Eigen::MatrixXd c_per_degree;
    // Beyond this a slope is not a face's (c's sd are tens; a degree moves them by a few).
    static constexpr double kMaxCPerDegree = 1e4;
    std::vector<Shape3dSource> sources;

    bool empty() const { return mean.cols() == 0; }
    int pointCount() const { return int(mean.cols()); }
    int modeCount() const { return int(modes.cols()); }
    // Depth (z range) over width (x range) of the mean: a mean face's is 0.57 (the depth prior's,
    // pose3d::kMeanFaceDepthRatio).
    double depthOverWidth() const;
    int viewCount() const;
};

}  // namespace aam
