// The 3D shape a model file keeps (aam train --3d; docs/pose3d.md): recovered from views of the
// person (the training photos' marks, tracked videos' points) and put into the 2D model's
// reference frame, so that the mean 3D shape at the reference pose projects onto the 2D mean
// shape the textures are sampled on.
#pragma once

#include "aam_model.h"
#include "shape3d.h"

#include <optional>
#include <string>
#include <vector>

namespace aam::pose3d {

// One set of views: the training photos' marks, or the tracked frames of one landmark file.
struct ViewSource {
    std::string name;
    std::vector<Shape> views;  // each with the model's point count, its own pixels
};

// Recovers the 3D shape from every source's views together (throws aam::Error naming the
// source whose point count is not the model's, or when the views cannot give a shape).
// `recovery`, when given, receives the recovery (the depth prior's effect, the views' poses).
Shape3dModel buildShape3dModel(const AamModel& model, const std::vector<ViewSource>& sources,
                               const RecoveryOptions& options = {}, Recovery* recovery = nullptr);

// The views of an `aam-track --landmarks-out` file as a source, checked against the model's
// point count (an aam::Error naming the file otherwise, or when it has no tracked frame).
ViewSource trackedSource(const std::string& path, int point_count);

// The stored model as the recovery's shape (reference-frame pixels).
Shape3d shapeOf(const Shape3dModel& model);

// The mean 3D shape turned by `yaw` degrees about the face's own vertical axis from the
// reference pose (positive: the head turned to the image's right), projected into the
// reference frame: 2D points, and each point's depth (larger = farther from the camera).
struct PosedShape {
    Shape points;
    Eigen::VectorXd depth;
    Eigen::Matrix3d rotation;  // face frame -> camera
};
PosedShape turnedMean(const Shape3dModel& model, double yaw_degrees);

// The head's yaw, pitch and roll (degrees, docs/pose3d.md's convention) in a photo from its
// fitted 2D points and the model's 3D shape: the weak-perspective view that best projects the
// shape onto them. Nothing for a model without a 3D shape.
std::optional<Angles> headAngles(const AamModel& model, const Shape& points);

// The same view in full: the angles, where it places the face, and its non-rigid weights.
// Nothing for a model without a 3D shape.
struct HeadView {
    Angles angles;
    double scale = 1;                 // photo pixels per reference-frame pixel
    Eigen::Vector2d translation;      // where the face frame's origin lands, photo pixels
    // The 3D shape's non-rigid weights, in sd of each mode. Not free of the pose: on the bundled
    // men's marked photos they predict the yaw with R^2 0.90-1.00 (docs/pose3d.md).
    Eigen::VectorXd weights_sd;
};
std::optional<HeadView> headView(const AamModel& model, const Shape& points);

}  // namespace aam::pose3d
