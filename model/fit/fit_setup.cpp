#include "fit_setup.h"

#include "error.h"
#include "image_io.h"
#include "landmarks.h"

#include <Eigen/Core>
#include <opencv2/imgproc.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>

namespace aam::fit {

Fitting makeFitting(const AamModel& model, const std::string& solver, const std::string& channels)
{
    // A fit's products are small (parameters x pixels); Eigen's OpenMP threads only wait for
    // each other on them, and far worse when the other core is busy. Fitting is one thread.
    Eigen::setNbThreads(1);
    FitModelOptions build;
    build.channels = channels == "all" ? FitChannels::All : FitChannels::Luminance;
    Fitting f{buildFitModel(model, build), {}};
    f.options.solver = parseSolver(solver);
    f.options.shape3d_weight = model.shape3d.empty() ? 0 : model.shape3d.fit_weight;
    return f;
}

void setShape3dWeight(Fitting& fitting, const AamModel& model, const std::string& model_path, double weight)
{
    if (!(weight >= 0) || !std::isfinite(weight))
        fail("--shape3d-weight wants a number of 0 or more, got " + std::to_string(weight));
    if (weight > 0 && model.shape3d.empty())
        fail(model_path + ": the model has no 3D shape, which --shape3d-weight needs (aam train --3d)");
    fitting.options.shape3d_weight = weight;
}

PointRegressor trainRefiner(const std::vector<AnnotatedImage>& marked, const AamModel& model)
{
    const auto begin = std::chrono::steady_clock::now();
    std::vector<cv::Mat> greys;
    std::vector<Shape> marks;
    for (const AnnotatedImage& a : marked) {
        if (pointCount(a.points) != model.pointCount())
            failAt(a.landmark_path, 0, "has " + std::to_string(pointCount(a.points)) + " points, the model " +
                                           std::to_string(model.pointCount()) + " (--refine wants the person's photos "
                                           "marked like the model's)");
        greys.push_back(loadImage(a.image_path, 1));
        marks.push_back(a.points);
    }
    if (marked.size() < 2)
        fail("--refine: a point regressor needs at least two marked photos, " +
             (marked.empty() ? std::string("found none") : "found only " + marked.front().landmark_path));
    PointRegressor r = trainPointRegressor(greys, marks);
    std::fprintf(stderr, "point regressor: trained on %zu marked photos in %.0f ms\n", marked.size(),
                 std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - begin).count());
    return r;
}

cv::Mat fitOverlay(const AamModel& model, const cv::Mat& photo, const Shape& points, const FaceParams* params)
{
    const Projection p = params ? project(model, photo, points, *params) : project(model, photo, points);
    cv::Mat left, right;
    if (photo.channels() == 1) {
        cv::cvtColor(photo, left, cv::COLOR_GRAY2RGB);
        cv::cvtColor(p.rebuilt, right, cv::COLOR_GRAY2RGB);
    } else {
        left = photo.clone();
        right = p.rebuilt;
    }
    auto at = [&](int k) { return cv::Point2d(points[2 * k], points[2 * k + 1]); };
    const int shift = 4;  // sub-pixel line ends
    auto fixed = [&](cv::Point2d q) { return cv::Point(int(std::lround(q.x * 16)), int(std::lround(q.y * 16))); };
    for (const Triangle& t : model.frame.triangles)
        for (int e = 0; e < 3; ++e)
            cv::line(left, fixed(at(t[std::size_t(e)])), fixed(at(t[std::size_t((e + 1) % 3)])),
                     cv::Scalar(40, 220, 60), 1, cv::LINE_AA, shift);
    for (int k = 0; k < model.pointCount(); ++k)
        cv::circle(left, fixed(at(k)), 2 * 16, cv::Scalar(250, 60, 40), cv::FILLED, cv::LINE_AA, shift);
    return sideBySide(left, right);
}

}  // namespace aam::fit
