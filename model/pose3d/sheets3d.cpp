#include "sheets3d.h"

#include "error.h"
#include "file_io.h"
#include "image_io.h"
#include "model3d.h"
#include "float_renderer.h"
#include "sheet_style.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <numbers>
#include <numeric>
#include <opencv2/imgproc.hpp>

namespace aam::pose3d {

namespace {

using sheet::asRgb;
using sheet::kBackground;
using sheet::label;

const Shape3dModel& shapeOfModel(const AamModel& model)
{
    if (model.shape3d.empty())
        fail("the model has no 3D shape (aam train --3d)");
    return model.shape3d;
}

double signedArea(const Shape& s, const Triangle& t)
{
    const double ax = s[2 * t[0]], ay = s[2 * t[0] + 1];
    return (s[2 * t[1]] - ax) * (s[2 * t[2] + 1] - ay) - (s[2 * t[1] + 1] - ay) * (s[2 * t[2]] - ax);
}

// The triangles that face the camera (their winding as in the 2D mean shape, where every one
// faces it), far to near: a painter's order, so a nose drawn over a cheek hides it.
std::vector<int> visibleFarToNear(const AamModel& model, const Shape& projected, const Eigen::VectorXd& depth,
                                  int& culled)
{
    const auto& triangles = model.frame.triangles;
    std::vector<int> order;
    std::vector<double> mean_depth(triangles.size());
    for (std::size_t i = 0; i < triangles.size(); ++i) {
        const Triangle& t = triangles[i];
        mean_depth[i] = (depth[t[0]] + depth[t[1]] + depth[t[2]]) / 3;
        if (signedArea(projected, t) * signedArea(model.frame.mean_shape, t) > 0)
            order.push_back(int(i));
    }
    culled = int(triangles.size() - order.size());
    std::stable_sort(order.begin(), order.end(),
                     [&](int a, int b) { return mean_depth[std::size_t(a)] > mean_depth[std::size_t(b)]; });
    return order;
}

cv::Mat avatarFrom(const AamModel& model, const cv::Mat& reference, double yaw, const Pose& placement, int width,
                   int height, Shape* points, int* culled)
{
    const AvatarGeometry geometry = avatarGeometry(model, yaw, placement);
    cv::Mat out(height, width, model.channels == 1 ? CV_8UC1 : CV_8UC3, cv::Scalar::all(255));
    cv::Mat mask(height, width, CV_8UC1, cv::Scalar(0));
    warpReferenceTriangles(model, reference, geometry.points, geometry.order, out, mask);
    if (points)
        *points = geometry.points;
    if (culled)
        *culled = geometry.culled;
    return asRgb(out);
}

cv::Mat meanReference(const AamModel& model)
{
    return referenceImage(model, model.texture.mean, model.alpha, model.beta);
}

// One panel of shapeViews: the mean's points seen along one axis, `across` and `down` the
// panel's image axes, `toward` the direction from the shape to the viewer.
struct Projection {
    const char* name;
    Eigen::Vector3d across, down, toward;
};

void drawPanel(cv::Mat& panel, const AamModel& model, const Projection& p, double scale)
{
    const Points3& mean = model.shape3d.mean;
    const Eigen::Vector3d centre = mean.rowwise().mean();
    auto at = [&](int j) {
        const Eigen::Vector3d q = mean.col(j) - centre;
        return cv::Point2d(panel.cols / 2.0 + scale * q.dot(p.across), panel.rows / 2.0 + scale * q.dot(p.down));
    };
    const auto& triangles = model.frame.triangles;
    std::vector<int> order(triangles.size());
    std::iota(order.begin(), order.end(), 0);
    auto nearness = [&](int i) {
        const Triangle& t = triangles[std::size_t(i)];
        return (mean.col(t[0]) + mean.col(t[1]) + mean.col(t[2])).dot(p.toward);
    };
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return nearness(a) < nearness(b); });
    for (int i : order) {
        const Triangle& t = triangles[std::size_t(i)];
        const Eigen::Vector3d normal =
            (mean.col(t[1]) - mean.col(t[0])).cross(mean.col(t[2]) - mean.col(t[0])).normalized();
        const double light = 0.35 + 0.65 * std::fabs(normal.dot(p.toward));
        const cv::Point corners[3] = {at(t[0]), at(t[1]), at(t[2])};
        cv::fillConvexPoly(panel, corners, 3, cv::Scalar(215 * light, 180 * light, 160 * light), cv::LINE_AA);
        cv::polylines(panel, std::vector<cv::Point>(corners, corners + 3), true, cv::Scalar(90, 70, 60), 1,
                      cv::LINE_AA);
    }
    for (int j = 0; j < mean.cols(); ++j)
        cv::circle(panel, at(j), 2, cv::Scalar(200, 30, 30), cv::FILLED, cv::LINE_AA);
    label(panel, p.name, {8, 20});
}

}  // namespace

Pose turntablePose(const AamModel& model, double max_yaw, int width, int height)
{
    // The box of every turned shape where placeShape puts it at scale 1 (about the 2D mean's
    // box centre), yaw sampled every 2.5 degrees.
    double lo[2] = {1e300, 1e300}, hi[2] = {-1e300, -1e300};
    const Pose unit{1.0, 0.0, 0.0, 0.0};
    const int steps = std::max(1, int(std::ceil(2 * std::fabs(max_yaw) / 2.5)));
    for (int k = 0; k <= steps; ++k) {
        const double yaw = -std::fabs(max_yaw) + 2 * std::fabs(max_yaw) * k / steps;
        const Shape p = placeShape(model, turnedMean(shapeOfModel(model), yaw).points, unit);
        for (int j = 0; j < pointCount(p); ++j)
            for (int a = 0; a < 2; ++a)
                lo[a] = std::min(lo[a], p[2 * j + a]), hi[a] = std::max(hi[a], p[2 * j + a]);
    }
    const double margin = kDefaultMargin * std::min(width, height);
    Pose pose;
    pose.scale = std::min((width - 2 * margin) / (hi[0] - lo[0]), (height - 2 * margin) / (hi[1] - lo[1]));
    // Pixel centres are integer coordinates: the frame spans -0.5 .. width - 0.5.
    pose.tx = (width - 1) / 2.0 - pose.scale * (lo[0] + hi[0]) / 2;
    pose.ty = (height - 1) / 2.0 - pose.scale * (lo[1] + hi[1]) / 2;
    return pose;
}

AvatarGeometry avatarGeometry(const AamModel& model, double yaw, const Pose& placement)
{
    const PosedShape posed = turnedMean(shapeOfModel(model), yaw);
    AvatarGeometry g;
    g.points = placeShape(model, posed.points, placement);
    g.depth = posed.depth;
    g.order = visibleFarToNear(model, g.points, g.depth, g.culled);
    return g;
}

cv::Mat shapeViews(const AamModel& model, int panel)
{
    const Shape3dModel& s = shapeOfModel(model);
    const Eigen::Vector3d range = s.mean.rowwise().maxCoeff() - s.mean.rowwise().minCoeff();
    const double scale = 0.8 * panel / std::max(range.maxCoeff(), 1e-9);
    // x to the image's right, y down, z away from the camera at yaw 0.
    const Projection views[3] = {
        {"front", {1, 0, 0}, {0, 1, 0}, {0, 0, -1}},
        {"side (from the image's right)", {0, 0, 1}, {0, 1, 0}, {1, 0, 0}},
        {"above (the camera below)", {1, 0, 0}, {0, 0, -1}, {0, -1, 0}},
    };
    const int top = 64, gap = 8;
    cv::Mat sheet(top + panel + gap, 3 * (panel + gap) + gap, CV_8UC3, kBackground);
    label(sheet, "Mean 3D shape (the face's own frame, one scale)", {10, 22}, 0.6);
    char line[200];
    std::snprintf(line, sizeof line, "depth %.2f of the width; %d non-rigid modes; reprojection %.2f px; %d views",
                  s.depthOverWidth(), s.modeCount(), s.rms_px, s.viewCount());
    label(sheet, line, {10, 48}, 0.45);
    for (int k = 0; k < 3; ++k) {
        cv::Mat cell(panel, panel, CV_8UC3, cv::Scalar::all(255));
        drawPanel(cell, model, views[k], scale);
        cell.copyTo(sheet(cv::Rect(gap + k * (panel + gap), top, panel, panel)));
    }
    return sheet;
}

cv::Mat avatarAtYaw(const AamModel& model, double yaw, const Pose& placement, int width, int height, Shape* points,
                    int* culled)
{
    return avatarFrom(model, meanReference(model), yaw, placement, width, height, points, culled);
}

std::vector<double> turntableYaws(int frames, double max_yaw)
{
    std::vector<double> yaws;
    for (int i = 0; i < frames; ++i)
        yaws.push_back(max_yaw * std::sin(2 * std::numbers::pi * i / frames));
    return yaws;
}

cv::Mat turntableSheet(const AamModel& model, double max_yaw, int steps, int cell)
{
    const cv::Mat reference = meanReference(model);
    const int top = 56, bottom = 30, gap = 6;
    cv::Mat sheet(top + cell + bottom, steps * (cell + gap) + gap, CV_8UC3, kBackground);
    label(sheet, "Turntable: the mean texture on the mean 3D shape, turned (positive yaw: to the image's right)",
          {10, 22}, 0.5);
    label(sheet, "triangles facing away culled, the rest drawn far to near", {10, 44}, 0.45);
    const Pose placement = turntablePose(model, max_yaw, cell, cell);
    for (int k = 0; k < steps; ++k) {
        const double yaw = steps > 1 ? -max_yaw + 2 * max_yaw * k / (steps - 1) : 0;
        int culled = 0;
        const cv::Mat face = avatarFrom(model, reference, yaw, placement, cell, cell, nullptr, &culled);
        const int x = gap + k * (cell + gap);
        face.copyTo(sheet(cv::Rect(x, top, cell, cell)));
        char text[64];
        std::snprintf(text, sizeof text, "yaw %+.0f (%d culled)", yaw, culled);
        label(sheet, text, {x + 8, top + cell + 20}, 0.45);
    }
    return sheet;
}

std::vector<std::uint8_t> turntableY4m(const AamModel& model, int frames, int fps, int size, double max_yaw)
{
    size &= ~1;  // 4:2:0 wants even sides
    const cv::Mat reference = meanReference(model);
    const Pose placement = turntablePose(model, max_yaw, size, size);
    char header[96];
    const int n = std::snprintf(header, sizeof header, "YUV4MPEG2 W%d H%d F%d:1 Ip A1:1 C420jpeg\n", size, size, fps);
    std::vector<std::uint8_t> bytes(header, header + n);
    cv::Mat yuv;
    for (double yaw : turntableYaws(frames, max_yaw)) {
        // OpenCV's RGB -> I420 is BT.601 studio range, what the project's Y4M reader expects.
        cv::cvtColor(avatarFrom(model, reference, yaw, placement, size, size, nullptr, nullptr), yuv,
                     cv::COLOR_RGB2YUV_I420);
        static const char kFrame[] = "FRAME\n";
        bytes.insert(bytes.end(), kFrame, kFrame + 6);
        bytes.insert(bytes.end(), yuv.data, yuv.data + yuv.total() * yuv.elemSize());
    }
    return bytes;
}

std::vector<std::string> writeShape3dSheets(const AamModel& model, const std::string& folder)
{
    shapeOfModel(model);
    std::vector<std::string> written;
    auto path = [&](const char* name) { return (std::filesystem::path(folder) / name).string(); };
    writePng(path("shape3d.png"), shapeViews(model));
    written.push_back(path("shape3d.png"));
    writePng(path("turntable.png"), turntableSheet(model));
    written.push_back(path("turntable.png"));
    writeFileAtomic(path("turntable.y4m"), turntableY4m(model));
    written.push_back(path("turntable.y4m"));
    return written;
}

}  // namespace aam::pose3d
