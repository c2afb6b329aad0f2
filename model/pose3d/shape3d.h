// A 3D shape for a 2D appearance model, recovered from the 2D landmarks of many frames of the
// person (docs/pose3d.md): non-rigid structure from motion under weak perspective. Frame f sees
// the 3D shape S_f = S0 + sum_k w_fk B_k (3 x n points) as x_f = s_f R_f S_f + t_f, R_f the top
// two rows of a rotation. The rigid part comes from Tomasi and Kanade's factorization with the
// metric upgrade; the modes and the per-frame weights by alternating least squares with a
// prior on the weights (the "practical start" of Torresani, Hertzmann and Bregler's EM-PPCA);
// the result is put in the face's own frame: the left-right symmetry plane is x = 0.
#pragma once

#include "landmarks.h"

#include <Eigen/Core>
#include <functional>
#include <string>
#include <utility>
#include <vector>

namespace aam::pose3d {

using Points3 = Eigen::Matrix3Xd;  // 3 x n

// Head pose in degrees, in the face's own frame (x to the face's left as seen in the image,
// y down, z away from the camera at yaw 0): yaw positive = the head turned to the image's right,
// pitch positive = the chin down, roll positive = counter-clockwise on screen.
struct Angles {
    double yaw = 0, pitch = 0, roll = 0;
};

// One frame's weak-perspective camera: image = scale * rotation.topRows(2) * S + translation.
struct View {
    double scale = 1;
    Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  // face frame -> camera frame
    Eigen::Vector2d translation = Eigen::Vector2d::Zero();
    Eigen::VectorXd weights;                                   // the non-rigid modes' weights
    double rms_px = 0;                                         // reprojection error of the frame
};

struct Shape3d {
    Points3 mean;                 // the face's own frame, the 2D points' units
    std::vector<Points3> modes;   // non-rigid modes, each of unit Frobenius norm
    Eigen::VectorXd mode_sd;      // sd of each mode's weight over the frames
    std::vector<std::pair<int, int>> mirror;  // left-right point pairs (a point on the plane pairs with itself)

    int pointCount() const { return int(mean.cols()); }
    Points3 shapeFor(const Eigen::VectorXd& weights) const;
};

// The depth prior (docs/pose3d.md, "Depth prior"): a face's depth over its width (the mean
// shape's z range over its x range; for iBUG 68 points, the nose tip to the jaw's ends over the
// jaw's ends apart) is about 0.57, that of the mean 68-point face (Multi-PIE mark-up) that
// hysts/pytorch_mpiigaze_demo ships, whose outer eye corners over its width (0.63) match this
// project's marks (0.60 franck, 0.64 cap12_edit); faces vary about it by some 15% (the sd of
// the log-normal prior).
constexpr double kMeanFaceDepthRatio = 0.57;
constexpr double kDepthRatioLogSd = 0.15;

struct RecoveryOptions {
    int modes = 3;             // non-rigid modes
    int rounds = 30;           // alternations
    double weight_prior = 0.01; // ridge on the weights, against the data (a unit mode moves a frame by its scale)
    // Strength of the prior on the face's depth / width (kMeanFaceDepthRatio), against the views'
    // evidence along the bas-relief family (docs/pose3d.md, "Depth prior"); 0: the views alone.
    double depth_prior = 1.0;
    // Called after every alternation (thousands of views take tens of seconds): the stage, the
    // rounds done and in all.
    std::function<void(const std::string& stage, int done, int total)> progress;
};

struct Recovery {
    Shape3d shape;
    std::vector<View> views;   // one per input frame
    double rms_px = 0;         // reprojection error over every frame and point
    double rigid_rms_px = 0;   // with the rigid shape alone
    // Singular values 3 and 1 of the centred measurements' ratio: near 0 the views barely turn
    // and the depth is not pinned by them (docs/pose3d.md: cap12_edit).
    double depth_condition = 0;
    // Whether the mean was held left-right symmetric (the views took it without a worse fit).
    bool symmetric = false;
    // The depth prior: depth / width as the views alone gave it, the scale the prior then put on
    // the depth (1: none), and the distinct views (2-degree yaw and pitch cells) weighed against it.
    double data_depth_ratio = 0;
    double depth_scale = 1;
    int distinct_views = 0;
};

// The left-right point pairs of a 2D shape that is nearly symmetric about a vertical line (a
// model's mean shape): for 68 points iBUG's (ibug68MirrorPairs), else each point paired with
// the nearest mirror image of a point, as a swap of the numbering.
std::vector<std::pair<int, int>> mirrorPairs(const Shape& symmetric_2d);
std::vector<std::pair<int, int>> ibug68MirrorPairs();

// Recovers the 3D shape from the frames' 2D points (each with the same point count, at least
// 3 frames). Throws aam::Error when the views cannot give a shape (too few, all alike).
Recovery recoverShape3d(const std::vector<Shape>& frames, const std::vector<std::pair<int, int>>& mirror,
                        const RecoveryOptions& options = {});

// What the depth prior did, one line ("depth prior 1: the views alone gave 1.11 (89 distinct
// views), scaled by 0.75 toward a mean face's 0.57"), or, with the prior off, what the views gave.
std::string depthPriorSummary(const Recovery& recovery, double strength);

// The pose and weights that best project the shape onto a frame's 2D points.
View fitView(const Shape3d& shape, const Shape& points, double weight_prior = 0.01);

// Angles of a face-to-camera rotation, and back.
Angles anglesOf(const Eigen::Matrix3d& rotation);
Eigen::Matrix3d rotationOf(const Angles& angles);

// The points a view projects the shape to (2D, the frames' pixels).
Shape project(const Shape3d& shape, const View& view);

// A frame's points mirrored left-right (x negated) and renumbered by the shape's point pairs:
// what the same face would give in the mirror image of the frame.
Shape mirrored(const Shape& points, const std::vector<std::pair<int, int>>& mirror);

// The mirror check, a test of the shape's face frame that needs no truth: a frame and its
// mirror image, each fitted as a view, must turn and roll the other way. |yaw + mirrored yaw|
// and |roll + mirrored roll|, degrees, for one frame; averaged over frames.
struct MirrorCheck {
    double yaw_deg = 0, roll_deg = 0;
};
MirrorCheck mirrorCheck(const Shape3d& shape, const Shape& points);
// The same, with the frame's own view already fitted (fitView(shape, points)).
MirrorCheck mirrorCheck(const Shape3d& shape, const Shape& points, const View& view);
MirrorCheck mirrorCheck(const Shape3d& shape, const std::vector<Shape>& frames);

}  // namespace aam::pose3d

namespace aam::pose3d {

// The frames of an `aam-track --landmarks-out` file (landmarks.h, where the fuzzer reaches it).
using TrackedPoints = TrackedLandmarks;
using aam::readTrackedLandmarks;

}  // namespace aam::pose3d
