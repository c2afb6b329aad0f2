#include "fit_common.h"

#include "error.h"
#include "landmarks.h"
#include "projection.h"

#include <Eigen/Core>
#include <opencv2/imgproc.hpp>
#include <chrono>
#include <cstdio>
#include <filesystem>

namespace aam::cli {



Shape readStartPoints(const std::string& path, const AamModel& model, const cv::Mat& photo)
{
    const Shape s = readLandmarks(path, photo.cols, photo.rows);
    if (pointCount(s) != model.pointCount())
        failAt(path, 0, "has " + std::to_string(pointCount(s)) + " points, the model " +
                            std::to_string(model.pointCount()));
    for (int k = 0; k < pointCount(s); ++k)
        if (!std::isfinite(s[2 * k]) || !std::isfinite(s[2 * k + 1]))
            failAt(path, 0, "point " + std::to_string(k + 1) + " is not a number");
    for (int k = 0; k < pointCount(s); ++k)
        if (!fit::withinStartReach(s.segment(2 * k, 2), photo.cols, photo.rows)) {
            char where[200];
            std::snprintf(where, sizeof where, "point %d (%g, %g) lies far outside the %dx%d photo", k + 1, s[2 * k],
                          s[2 * k + 1], photo.cols, photo.rows);
            failAt(path, 0, std::string(where) + " (a start must lie within the photo or its own size around it)");
        }
    return s;
}


nlohmann::json fitJson(const fit::FitResult& r, const fit::FittedParams& params, double milliseconds)
{
    const Similarity placed = inverseSimilarity(params.to_frame);  // reference frame -> photo
    std::vector<double> points(r.points.data(), r.points.data() + r.points.size());
    return {{"converged", r.converged},
            {"reason", r.reason},
            {"residual", r.residual},
            {"iterations", r.iterations},
            {"settled", r.settled},
            {"milliseconds", milliseconds},
            {"times_ms",
             {{"warp", r.times.warp},
              {"error", r.times.error},
              {"solve", r.times.solve},
              {"update", r.times.update},
              {"shape3d", r.times.shape3d}}},
            // With the 2D+3D constraint: how far the points end from the 3D shape's projection.
            {"shape3d_rms_px", r.shape3d_rms_px < 0 ? nlohmann::json(nullptr) : nlohmann::json(r.shape3d_rms_px)},
            {"pose",
             {{"scale", placed.scale()}, {"rotation_rad", placed.rotation()}, {"tx", placed.tx}, {"ty", placed.ty}}},
            {"c", std::vector<double>(params.c.data(), params.c.data() + params.c.size())},
            {"alpha", params.alpha},
            {"beta", params.beta},
            {"landmarks", points}};
}

void makeOutputFolder(const std::string& path)
{
    std::error_code ec;
    std::filesystem::create_directories(path, ec);
    if (ec || !std::filesystem::is_directory(path))
        failAt(path, 0, "cannot create the folder" + (ec ? ": " + ec.message() : std::string()));
}

}  // namespace aam::cli
