// aam fit MODEL IMAGE... [--init PTS | --box X,Y,W,H | --auto] [-o OUT.pts | --out DIR] [--json]
//         [--overlay OUT.png] [--solver project-out|simultaneous] [--channels luminance|all]
//         [--refine DIR]...
#include "commands.h"
#include "fit_common.h"

#include "dataset.h"
#include "detect.h"
#include "error.h"
#include "evaluation.h"
#include "image_io.h"
#include "landmarks.h"
#include "expression_apart.h"
#include "model3d.h"
#include "params.h"

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>

namespace {

namespace fs = std::filesystem;

cv::Rect2d parseBox(const std::string& text, int width, int height)
{
    double v[4];
    char tail = 0;
    if (std::sscanf(text.c_str(), "%lf,%lf,%lf,%lf%c", &v[0], &v[1], &v[2], &v[3], &tail) != 4)
        aam::fail("--box wants X,Y,W,H in photo pixels, got '" + text + "'");
    for (double x : v)
        if (!std::isfinite(x))
            aam::fail("--box '" + text + "': a value is not a number");
    const cv::Rect2d box(v[0], v[1], v[2], v[3]);
    if (!(box.width >= 8 && box.height >= 8))
        aam::fail("--box '" + text + "': the box must be at least 8 pixels wide and high");
    const cv::Rect2d inside = box & cv::Rect2d(0, 0, width, height);
    if (inside.area() < 0.5 * box.area())
        aam::fail("--box '" + text + "' lies mostly outside the photo (" + std::to_string(width) + "x" +
                  std::to_string(height) + ")");
    return box;
}

struct Args {
    std::string model, init_points, box, out_pts, out_dir, overlay, solver = "project-out", channels = "luminance";
    std::vector<std::string> images, refine;
    bool automatic = false, json = false;
    bool init_given = false, box_given = false;  // also when given empty: that is no start, not "automatic"
    double lost_residual = 0;  // 0: the fitter's default
    double shape3d_weight = -1;  // < 0: the model's own (Shape3dModel::fit_weight)
};

std::string ptsPathFor(const Args& a, const std::string& image)
{
    if (!a.out_dir.empty())
        return (fs::path(a.out_dir) / (fs::path(image).stem().string() + ".pts")).string();
    return a.out_pts;
}

std::string overlayPathFor(const Args& a, const std::string& image)
{
    if (a.overlay.empty() || a.images.size() == 1)
        return a.overlay;
    return (fs::path(a.overlay) / (fs::path(image).stem().string() + ".png")).string();
}

int runFit(const Args& a)
{
    if (int(a.init_given) + int(a.box_given) + int(a.automatic) > 1)
        aam::fail("give one of --init, --box and --auto");
    if (!a.out_pts.empty() && a.images.size() > 1)
        aam::fail("-o names one .pts file; with several photos use --out DIR");
    if (a.init_given && a.init_points.empty())
        aam::fail("--init wants the photo's points file (.pts or .asf), got ''");
    if (a.init_given && a.images.size() > 1)
        aam::fail("--init gives the points of one photo; fit several photos one at a time or with --auto");
    if (!a.out_dir.empty())
        aam::cli::makeOutputFolder(a.out_dir);
    if (!a.overlay.empty() && a.images.size() > 1)
        aam::cli::makeOutputFolder(a.overlay);
    const aam::AamModel model = aam::loadModel(a.model);
    aam::fit::Fitting fitting = aam::fit::makeFitting(model, a.solver, a.channels);
    if (a.lost_residual > 0)
        fitting.options.lost_residual = a.lost_residual;
    if (a.shape3d_weight >= 0)
        aam::fit::setShape3dWeight(fitting, model, a.model, a.shape3d_weight);
    std::optional<aam::fit::PointRegressor> refiner;
    if (!a.refine.empty())
        refiner = aam::fit::trainRefiner(aam::readDataset(a.refine, true), model);
    nlohmann::json all = nlohmann::json::array();
    int lost = 0;
    for (const std::string& path : a.images) {
        const cv::Mat photo = aam::loadImage(path, model.channels);
        const auto begin = std::chrono::steady_clock::now();
        const aam::fit::ImagePyramid pyramid = aam::fit::buildPyramid(fitting.fm, photo, path);
        aam::fit::FitResult r;
        if (a.init_given) {
            const aam::Shape start = aam::cli::readStartPoints(a.init_points, model, photo);
            r = aam::fit::fitFrom(fitting.fm, pyramid, start, fitting.options);
        } else if (a.box_given) {
            const cv::Rect2d box = parseBox(a.box, photo.cols, photo.rows);
            r = aam::fit::fitFrom(fitting.fm, pyramid, aam::fit::meanShapeInBox(model, box), fitting.options);
        } else {
            r = aam::fit::fitAutomatic(fitting.fm, pyramid, fitting.options);
        }
        if (r.points.size() == 0)  // no place to start from at all: nothing to write
            aam::failAt(path, 0, r.reason);
        if (refiner)
            r.points = aam::fit::applyPointRegressor(*refiner, aam::greyOf(photo), r.points);
        const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - begin).count();
        lost += !r.converged;
        const aam::fit::FittedParams params = aam::fit::paramsFor(model, photo, r.points);
        const std::string pts = ptsPathFor(a, path);
        if (pts == "-")
            std::cout << aam::ptsText(r.points);
        else if (!pts.empty())
            aam::writePts(pts, r.points);
        const std::string overlay = overlayPathFor(a, path);
        if (!overlay.empty())
            aam::writePng(overlay, aam::fit::fitOverlay(model, photo, r.points));
        nlohmann::json j = aam::cli::fitJson(r, params, ms);
        j["image"] = path;
        j["refined"] = refiner.has_value();
        // The head's pose from the model's 3D shape (aam train --3d), when it has one: the view
        // that best projects the shape onto the fitted points, and that view's non-rigid weights.
        if (const std::optional<aam::pose3d::HeadView> head = aam::pose3d::headView(model, r.points)) {
            j["yaw"] = head->angles.yaw;
            j["pitch"] = head->angles.pitch;
            j["roll"] = head->angles.roll;
            j["head_scale"] = head->scale;
            j["head_translation"] = {head->translation.x(), head->translation.y()};
            j["shape3d_weights_sd"] = std::vector<double>(head->weights_sd.data(),
                                                          head->weights_sd.data() + head->weights_sd.size());
            // The expression apart from the turn: c at the model's reference pose.
            if (aam::pose3d::hasCByAngles(model)) {
                const aam::Vec e = aam::pose3d::expressionOf(model, params.c, head->angles);
                j["expression_c"] = std::vector<double>(e.data(), e.data() + e.size());
            }
        }
        if (!pts.empty() && pts != "-")
            j["points"] = pts;
        all.push_back(j);
        if (!a.json)
            std::fprintf(stderr, "%s: %s, residual %.3f, %d iterations, %.2f ms%s%s%s\n", path.c_str(),
                         r.converged ? "converged" : "lost", r.residual, r.iterations, ms,
                         refiner ? ", points refined" : "", r.reason.empty() ? "" : ": ", r.reason.c_str());
    }
    if (a.json)
        std::cout << (all.size() == 1 ? all[0] : all).dump(2) << "\n";
    // Lost fits are still written (a person may want to look), but say so in the exit code.
    return lost ? 3 : 0;
}

aam::cli::CommandSetup fitSetup = [](CLI::App& app) {
    auto args = std::make_shared<Args>();
    app.add_option("model", args->model, "model file (aam train)")->required();
    app.add_option("images", args->images, "photos to fit")->required();
    CLI::Option* init = app.add_option("--init", args->init_points, "start from these points (.pts or .asf of the photo)");
    CLI::Option* box =
        app.add_option("--box", args->box, "start from the mean shape in this face box X,Y,W,H (photo pixels)");
    app.add_flag("--auto", args->automatic, "find the face by the model's own mean face (the default)");
    app.add_option("-o,--output", args->out_pts, "write the fitted points here (.pts; - for stdout)");
    app.add_option("--out", args->out_dir, "write NAME.pts for each photo into this folder");
    app.add_flag("--json", args->json, "print c, the pose, residual, iterations, verdict and time as JSON");
    app.add_option("--overlay", args->overlay,
                   "draw the fitted mesh over the photo beside the model's rebuild (PNG; a folder for several photos)");
    app.add_option("--solver", args->solver, "project-out (fast) or simultaneous (appearance far from the mean)")
        ->check(CLI::IsMember({"project-out", "simultaneous"}));
    app.add_option("--lost-residual", args->lost_residual, "judge a fit lost beyond this residual (default 0.35)")
        ->check(CLI::Range(0.0, 10.0));
    app.add_option("--shape3d-weight", args->shape3d_weight, aam::fit::kShape3dWeightHelp)->check(CLI::Range(0.0, 100.0));
    app.add_option("--channels", args->channels, "a colour model fits on its luminance or on all three channels")
        ->check(CLI::IsMember({"luminance", "all"}));
    app.add_option("--refine", args->refine,
                   "refine the fitted points by a point regressor trained on the person's marked photos in this "
                   "folder (repeatable; e.g. the model's training photos; 0.5 s to read and train on 18, 0.4 ms a fit)")
        ->expected(1)
        ->check(CLI::ExistingDirectory);
    return [args, init, box] {
        args->init_given = init->count() > 0;
        args->box_given = box->count() > 0;
        return runFit(*args);
    };
};

AAM_COMMAND(32, "fit", "find the model's face in photos: landmarks, c, pose (exit 3 when a fit is lost)", fitSetup);

}  // namespace
