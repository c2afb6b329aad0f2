// What the device runtime needs to turn the head (the .aamq's HEAD_3D section; docs/pose3d.md,
// "The avatar at a pose"): a depth for every point of the 2D shape of c, linear in c like the
// shape itself, so that the board lifts the 2D face to 3D with n*m multiply-adds a frame.
#pragma once

#include "aam_model.h"

#include <Eigen/Core>

namespace aam::pose3d {

// depth(c) = mean + per_sd * (c / sd), in reference-frame pixels (larger = farther from the
// camera at the reference pose). The mean is the 3D mean shape's depth at the reference pose;
// each appearance mode's column is the depth change of the 3D explanation of that mode's 2D
// shape change: the 3D shape's non-rigid modes (held near their spread by a light prior), a
// small turn about each axis, a scale and a shift, fitted to the 2D change by least squares.
// A mode that turns the head in 2D is thereby turned in depth too.
struct HeadDepth {
    Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  // face frame -> reference camera
    double pivot = 0;        // the depth the head turns about: the mean's mean depth
    Eigen::VectorXd mean;    // n
    Eigen::MatrixXd per_sd;  // n x m
    // How much of the appearance modes' 2D shape change the 3D explanations reproduce (1 - the
    // residual's share of the squared change, over all modes at +1 sd).
    double explained = 0;
};

// Throws aam::Error for a model without a 3D shape.
HeadDepth headDepth(const AamModel& model);

}  // namespace aam::pose3d
