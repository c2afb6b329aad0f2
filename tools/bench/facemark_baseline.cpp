// aam-fit-baseline: OpenCV contrib's FacemarkAAM (cv::face, module opencv_face) on exactly the
// protocol of `aam evaluate MODEL data/cootes/test --fit --perturb 0.05,0.05,5 --trials 10
// --seed 42`, so that our fitter and this one can be compared on the same photos and starts.
//
// Trains on DATA/cootes/train, then for every model scale (--scales, FacemarkAAM fits at one
// scale per call, there is no coarse-to-fine) fits each photo of DATA/cootes/test from 10
// perturbed starts. The starts are our own perturbedStart (model/fit/evaluation.cpp), the same
// mt19937 seeded 42 drawn in photo then trial order, applied to FacemarkAAM's mean shape s0.
//
// How the start reaches FacemarkAAM: fitConfig() ignores the face rectangle's contents (it only
// counts the rectangles) and starts from R * scale * s0 + t of its Config. So the start shape
// is turned into that similarity exactly (closed-form least squares from s0; the residual is
// printed and is rounding only), the rectangle passed is the start's bounding box.
//
//   aam-fit-baseline [--data DIR] [--scales 1,2,4] [--json]
#include "dataset.h"
#include "error.h"
#include "evaluation.h"

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <opencv2/face/facemarkAAM.hpp>
#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <numeric>

namespace {

using cv::face::FacemarkAAM;
using Clock = std::chrono::steady_clock;

double millisecondsSince(Clock::time_point begin)
{
    return std::chrono::duration<double, std::milli>(Clock::now() - begin).count();
}

aam::Shape toShape(const std::vector<cv::Point2f>& points)
{
    aam::Shape s(2 * points.size());
    for (std::size_t k = 0; k < points.size(); ++k) {
        s[2 * k] = points[k].x;
        s[2 * k + 1] = points[k].y;
    }
    return s;
}

// A fit's landmarks (one Mat of Point2f) as our shape, checked for the point count.
aam::Shape toShape(const cv::Mat& found, int point_count)
{
    if (found.type() != CV_32FC2 || int(found.total()) != point_count || !found.isContinuous())
        aam::fail("FacemarkAAM returned " + std::to_string(found.total()) + " points, not " +
                  std::to_string(point_count));
    const auto* p = found.ptr<cv::Point2f>();
    return toShape(std::vector<cv::Point2f>(p, p + point_count));
}

std::vector<cv::Point2f> toPoints(const aam::Shape& s)
{
    std::vector<cv::Point2f> points;
    for (int k = 0; k < aam::pointCount(s); ++k)
        points.emplace_back(float(s[2 * k]), float(s[2 * k + 1]));
    return points;
}

// The similarity start = [a -b; b a] * s0 + t that FacemarkAAM's Config expresses as
// R (rotation), scale and t, by least squares; `residual_px` is its largest point miss.
FacemarkAAM::Config configFor(const aam::Shape& s0, const aam::Shape& start, int scale_index, double& residual_px)
{
    const int n = aam::pointCount(s0);
    double px = 0, py = 0, qx = 0, qy = 0;
    for (int k = 0; k < n; ++k) {
        px += s0[2 * k] / n, py += s0[2 * k + 1] / n;
        qx += start[2 * k] / n, qy += start[2 * k + 1] / n;
    }
    double dot = 0, cross = 0, norm = 0;
    for (int k = 0; k < n; ++k) {
        const double x = s0[2 * k] - px, y = s0[2 * k + 1] - py;
        const double u = start[2 * k] - qx, v = start[2 * k + 1] - qy;
        dot += x * u + y * v, cross += x * v - y * u, norm += x * x + y * y;
    }
    const double a = dot / norm, b = cross / norm, scale = std::hypot(a, b);
    const double tx = qx - (a * px - b * py), ty = qy - (b * px + a * py);
    residual_px = 0;
    for (int k = 0; k < n; ++k)
        residual_px = std::max(residual_px, std::hypot(a * s0[2 * k] - b * s0[2 * k + 1] + tx - start[2 * k],
                                                       b * s0[2 * k] + a * s0[2 * k + 1] + ty - start[2 * k + 1]));
    const cv::Mat rotation = (cv::Mat_<float>(2, 2) << a / scale, -b / scale, b / scale, a / scale);
    return FacemarkAAM::Config(rotation, cv::Point2f(float(tx), float(ty)), float(scale), scale_index);
}

double median(std::vector<double> v)
{
    std::sort(v.begin(), v.end());
    return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

}  // namespace

int main(int argc, char** argv)
{
    CLI::App app{"aam-fit-baseline: OpenCV's FacemarkAAM on the perturbed-box fitting protocol of aam evaluate"};
    std::string data = AAM_DATA_DIR;
    std::vector<float> scales{1, 2, 4};
    bool json = false;
    app.add_option("--data", data, "data folder with cootes/train and cootes/test")->capture_default_str();
    app.add_option("--scales", scales, "FacemarkAAM model scales to train, each measured on its own")
        ->delimiter(',')
        ->capture_default_str();
    app.add_flag("--json", json, "print one JSON object");
    CLI11_PARSE(app, argc, argv);

    // Defaults except what training here needs: no model file written, no progress printing.
    FacemarkAAM::Params params;
    params.scales = scales;
    params.save_model = false;
    params.verbose = false;
    cv::Ptr<FacemarkAAM> facemark = FacemarkAAM::create(params);

    // Photos as OpenCV reads them (BGR); FacemarkAAM makes them grey itself.
    const auto train = aam::readDataset({data + "/cootes/train"}, true);
    const auto test = aam::readDataset({data + "/cootes/test"}, true);
    for (const auto& a : train) {
        std::vector<cv::Point2f> marks = toPoints(a.points);
        facemark->addTrainingSample(cv::imread(a.image_path, cv::IMREAD_COLOR), marks);
    }
    const auto training_begin = Clock::now();
    facemark->training();
    const double training_ms = millisecondsSince(training_begin);
    FacemarkAAM::Data model;
    facemark->getData(&model);
    const aam::Shape s0 = toShape(model.s0);

    const aam::fit::Perturbation perturb{0.05, 0.05, 5};
    const aam::fit::EyeGroups eyes = aam::fit::defaultEyeGroups(aam::pointCount(test.front().points));
    const int trials = 10;
    nlohmann::json settings = nlohmann::json::array();
    if (!json)
        std::printf("trained on %zu photos in %.0f ms; %d OpenCV threads\n%-6s %-12s %5s %10s %10s %10s\n",
                    train.size(), training_ms, cv::getNumThreads(), "scale", "photo", "trial", "error px",
                    "normalised", "ms");
    for (int scale_index = 0; scale_index < int(scales.size()); ++scale_index) {
        std::mt19937 rng(42);  // every scale sees the same 40 starts as `aam evaluate`
        std::vector<double> errors_px, errors_norm, times;
        double worst_residual = 0;
        nlohmann::json fits = nlohmann::json::array();
        for (const auto& a : test) {
            const cv::Mat photo = cv::imread(a.image_path, cv::IMREAD_COLOR);
            const double eye = aam::fit::eyeDistance(a.points, eyes);
            for (int t = 0; t < trials; ++t) {
                const aam::Shape start = aam::fit::perturbedStart(s0, a.points, perturb, rng);
                double residual = 0;
                const std::vector<FacemarkAAM::Config> config{configFor(s0, start, scale_index, residual)};
                worst_residual = std::max(worst_residual, residual);
                const std::vector<cv::Rect> face{cv::Rect(aam::fit::boundingBox(start))};
                // Mats, not vector<vector<Point2f>>: 4.6 sizes the latter for 68 points and then
                // leaves our 58 unwritten (zeros); a Mat element is reallocated to fit.
                std::vector<cv::Mat> found;
                const auto begin = Clock::now();
                facemark->fitConfig(photo, face, found, config);
                const double ms = millisecondsSince(begin);
                const double err = aam::fit::meanPointError(toShape(found.at(0), aam::pointCount(a.points)), a.points);
                errors_px.push_back(err);
                errors_norm.push_back(err / eye);
                times.push_back(ms);
                fits.push_back({{"image", a.name}, {"trial", t}, {"error_px", err}, {"error_normalised", err / eye},
                                {"milliseconds", ms}});
                if (!json)
                    std::printf("%-6g %-12s %5d %10.3f %10.4f %10.1f\n", scales[scale_index], a.name.c_str(), t, err,
                                err / eye, ms);
            }
        }
        const double n = double(errors_px.size());
        const double close =
            double(std::count_if(errors_norm.begin(), errors_norm.end(), [](double e) { return e < 0.05; }));
        const nlohmann::json summary = {
            {"model_scale", scales[scale_index]},
            {"fits", errors_px.size()},
            {"mean_error_px", std::accumulate(errors_px.begin(), errors_px.end(), 0.0) / n},
            {"mean_error_normalised", std::accumulate(errors_norm.begin(), errors_norm.end(), 0.0) / n},
            {"share_below_0_05", close / n},
            {"median_ms", median(times)},
            {"worst_ms", *std::max_element(times.begin(), times.end())},
            {"start_similarity_residual_px", worst_residual}};
        settings.push_back({{"summary", summary}, {"fits", fits}});
        if (!json)
            std::printf("scale %g: %zu fits, mean error %.3f px, %.4f of the eye distance, %.1f%% below 0.05; "
                        "%.1f ms median, %.1f ms worst a fit (start residual %.1e px)\n",
                        scales[scale_index], errors_px.size(), double(summary["mean_error_px"]),
                        double(summary["mean_error_normalised"]), 100 * close / n, double(summary["median_ms"]),
                        double(summary["worst_ms"]), worst_residual);
    }
    if (json)
        std::cout << nlohmann::json{{"training_ms", training_ms},
                                    {"training_photos", train.size()},
                                    {"scales", scales},
                                    {"perturb", "0.05,0.05,5"},
                                    {"trials", trials},
                                    {"seed", 42},
                                    {"opencv_threads", cv::getNumThreads()},
                                    {"settings", settings}}
                         .dump(2)
                  << "\n";
    else
        std::printf("training %.0f ms (scales %zu)\n", training_ms, scales.size());
    return 0;
}
