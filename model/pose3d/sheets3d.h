// Pictures of a model's 3D shape (aam train --3d --sheets): the mean 3D shape from the front,
// the side and above, and a turntable of the avatar: the mean texture warped onto the mean 3D
// shape turned and projected (the model's piecewise-affine warp), triangles facing away culled
// and the rest drawn far to near. RGB 8-bit images.
#pragma once

#include "aam_model.h"
#include "float_renderer.h"

#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace aam::pose3d {

// The mean 3D shape in three shaded panels of `panel` pixels (front, side, above) at one scale.
cv::Mat shapeViews(const AamModel& model, int panel = 300);

// Where a turntable's frames put the face: one scale and centre for every yaw in
// -max_yaw..+max_yaw, so that the turned head stays whole inside width x height (a 5% margin)
// and keeps its size from frame to frame (a deep shape's box at 30 degrees is wider than the
// frontal face's).
Pose turntablePose(const AamModel& model, double max_yaw, int width, int height);

// Where the avatar's landmarks go at `yaw` degrees of turn from the reference pose, placed by
// `placement`, each one's depth (larger = farther), and the mesh triangles to draw:
// those facing the camera (their winding as in the 2D mean shape), far to near by their mean
// depth, so that a nearer one is drawn over a farther one; `culled` counts the rest.
struct AvatarGeometry {
    Shape points;
    Eigen::VectorXd depth;
    std::vector<int> order;
    int culled = 0;
};
AvatarGeometry avatarGeometry(const AamModel& model, double yaw, const Pose& placement);

// The avatar (mean texture) at `yaw` degrees of turn from the reference pose, placed by
// `placement`, width x height RGB on white. `points`, when given, receives where the landmarks
// were drawn, `culled` how many triangles faced away.
cv::Mat avatarAtYaw(const AamModel& model, double yaw, const Pose& placement, int width, int height,
                    Shape* points = nullptr, int* culled = nullptr);

// The turntable's yaws: `frames` values from 0 to +max, down to -max and back towards 0.
std::vector<double> turntableYaws(int frames, double max_yaw = 30);

// A labelled row of the avatar at -max_yaw .. +max_yaw in `steps` equal steps.
cv::Mat turntableSheet(const AamModel& model, double max_yaw = 30, int steps = 7, int cell = 200);

// The turntable as a YUV4MPEG2 (4:2:0) clip of turntableYaws(frames, max_yaw), `fps` frames a
// second, size x size.
std::vector<std::uint8_t> turntableY4m(const AamModel& model, int frames = 48, int fps = 24, int size = 200,
                                       double max_yaw = 30);

// Writes shape3d.png, turntable.png and turntable.y4m into `folder`; returns the paths. The
// model must have a 3D shape.
std::vector<std::string> writeShape3dSheets(const AamModel& model, const std::string& folder);

}  // namespace aam::pose3d
