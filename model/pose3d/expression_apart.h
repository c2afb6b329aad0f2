// The expression apart from the head's pose (issue 23; docs/pose3d.md, "The expression apart
// from the pose"): c's change with the head's angles, learnt over the training frames, so that
// the head's turn can be taken out of c and put back at another pose. The view-based AAM of
// Cootes, Walker and Taylor ("View-based active appearance models", 2000) regresses c on the
// angle; here c on yaw, pitch and roll together:
//
//     c ~ e + J (a - a_ref),     a = the head's angles in degrees (pose3d::headAngles),
//                                a_ref = the reference pose's (the 2D mean's),
//
// J the least-squares slope over frames of the person. The expression e = c - J (a - a_ref) is
// what c would be at the reference pose, which is also the pose the runtime assumes for c when it
// turns the head (Renderer::render with a HeadPose): both the shape and the texture's share of
// the turn leave it, which the 3D shape's frontal view alone could not do for the texture. The
// board puts the turn back with the same J (aam export's C_BY_ANGLES, aamrt::cAtHead).
#pragma once

#include "aam_model.h"
#include "shape3d.h"

#include <string>
#include <vector>

namespace aam::pose3d {

// Below this spread (degrees, sd over the training frames) an angle's slope is left at 0: a turn
// the frames hardly make cannot be told from the expressions they happen to wear with it.
constexpr double kMinAngleSpreadDeg = 1.0;

struct CByAngles {
    Eigen::MatrixXd per_degree;        // m x 3: c's change per degree of yaw, pitch, roll
    double explained = 0;              // share of c's variance over the frames the angles explain
    Angles spread;                     // sd of each angle over the frames, degrees
    int frames = 0;
};

// Fits J over frames of the person, c[i] each frame's c and points[i] its points (its own
// pixels), whose view gives the angles: the head's pose in the picture, its tilt in the picture
// included (the texture follows a tilt under a lamp above, though the 2D pose takes the tilt out
// of the shape: learnt against the angles c's own shape shows, franck's e still told the tilt
// with R^2 0.71 over his video, against 0.01 so). The frames should be spread over the
// person's poses as they come, not chosen for extremes: the extremes' expressions go with their
// turns by chance (franck's 120 frames aam build trains on left the yaw predictable from e with
// R^2 0.25, 120 frames evenly spread over his video 0.04). Needs the model's 3D shape
// (aam::Error otherwise, or when a c has not the model's mode count).
CByAngles fitCByAngles(const AamModel& model, const std::vector<Vec>& c, const std::vector<Shape>& points);

// Over the model's training frames: points[i] the marks of training_params[i].
CByAngles fitCByAngles(const AamModel& model, const std::vector<Shape>& points);

// "the expression apart from the pose: the head's angles explain 41% of c's variance over 120
// frames (their sd: yaw 7.9, pitch 4.1, roll 3.0 degrees)"
std::string describe(const CByAngles& fit);

// The reference pose's angles (where the 2D mean shape looks), degrees.
Angles referenceAngles(const AamModel& model);

// e = c - J (seen - a_ref), `seen` the angles of the points c was seen with (headAngles): the
// expression at the reference pose. The model must carry J (shape3d.c_per_degree non-empty).
Vec expressionOf(const AamModel& model, const Vec& c, const Angles& seen);

// Whether the model carries J (a model trained with --3d before it did does not).
inline bool hasCByAngles(const AamModel& model)
{
    return !model.shape3d.empty() && model.shape3d.c_per_degree.rows() > 0;
}

}  // namespace aam::pose3d
