// aam project MODEL IMAGE POINTS [--json] [-o SIDE_BY_SIDE.png]
// aam evaluate MODEL DIR... [--json] [--out DIR]
//              [--fit [--init box|auto] [--perturb SHIFT,SCALE,DEGREES] [--trials N] [--seed S] ...]
#include "commands.h"
#include "fit_common.h"

#include "dataset.h"
#include "detect.h"
#include "evaluation.h"
#include "error.h"
#include "file_io.h"
#include "image_io.h"
#include "landmarks.h"
#include "params.h"
#include "projection.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <numeric>
#include <random>
#include <unistd.h>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>

namespace {

std::vector<double> toList(const aam::Vec& v)
{
    return std::vector<double>(v.data(), v.data() + v.size());
}

nlohmann::json projectionJson(const std::string& name, const aam::Projection& p)
{
    return {{"image", name},
            {"shape_rms_px", p.shape_rms_px},
            {"texture_rms", p.texture_rms},
            {"psnr_db", p.psnr_db},
            {"c", toList(p.c)},
            {"b_shape", toList(p.b_shape)},
            {"b_texture", toList(p.b_texture)},
            {"pose", {{"scale", p.to_frame.scale()}, {"rotation_rad", p.to_frame.rotation()}}},
            {"alpha", p.alpha},
            {"beta", p.beta}};
}


aam::cli::CommandSetup projectSetup = [](CLI::App& app) {
    struct Args {
        std::string model, image, points, output;
        bool json = false;
    };
    auto args = std::make_shared<Args>();
    app.add_option("model", args->model, "model file")->required();
    app.add_option("image", args->image, "photo")->required();
    app.add_option("points", args->points, "its landmarks (.pts or .asf)")->required();
    app.add_option("-o,--output", args->output, "write original and rebuild side by side (PNG)");
    app.add_flag("--json", args->json, "print one JSON object");
    return [args] {
        aam::AamModel model = aam::loadModel(args->model);
        cv::Mat photo;  // decoded once: landmark check, projection and the side-by-side
        const aam::AnnotatedImage a = aam::readAnnotatedImage(args->image, args->points, &photo, model.channels);
        aam::Projection p = aam::project(model, photo, a.points);
        if (!args->output.empty())
            aam::writePng(args->output, aam::sideBySide(photo, p.rebuilt));
        if (args->json) {
            std::cout << projectionJson(args->image, p).dump(2) << "\n";
        } else {
            std::printf("shape RMS error   %.3f px\ntexture RMS error %.3f grey levels\nPSNR              %.2f dB\n"
                        "c                 %s\n",
                        p.shape_rms_px, p.texture_rms, p.psnr_db, aam::formatParams(p.c).c_str());
            if (!args->output.empty())
                std::printf("side by side written to %s\n", args->output.c_str());
        }
        return 0;
    };
};

struct FitEvaluation {
    std::string init = "box", perturb, solver = "project-out", channels = "luminance", eyes;
    int trials = 0;  // 0: 10 with --perturb, else 1
    unsigned seed = 42;
    double lost_residual = 0;  // 0: the fitter's default
    double shape3d_weight = -1;  // < 0: the model's own (Shape3dModel::fit_weight)
    std::string model_path;      // for errors about the model
    std::vector<std::string> refine;  // folders of marked photos for a point regressor (none: no refinement)
};

nlohmann::json trialJson(const aam::fit::FitTrial& f)
{
    return {{"image", f.image},         {"trial", f.trial},
            {"error_px", f.error_px},   {"error_normalised", f.error_normalised},
            {"milliseconds", f.milliseconds}, {"model_limit_px", f.model_limit_px},
            {"iterations", f.iterations}, {"residual", f.residual},
            {"converged", f.converged}};
}

// Fits every annotated photo (from its marks' box, perturbed; found automatically; or from a
// previous frame's result) and compares the fit with the marks.
int evaluateFits(const aam::AamModel& model, const std::vector<aam::AnnotatedImage>& set, const FitEvaluation& e,
                 const std::string& out_dir, bool json)
{
    namespace fit = aam::fit;
    using Start = fit::EvaluationProtocol::Start;
    fit::EvaluationProtocol protocol;
    protocol.start = e.init == "auto" ? Start::Automatic : e.init == "track" ? Start::Tracking : Start::Box;
    protocol.eyes =
        e.eyes.empty() ? fit::defaultEyeGroups(model.pointCount()) : fit::parseEyeGroups(e.eyes, model.pointCount());
    if (!e.perturb.empty())
        protocol.perturb = fit::parsePerturbation(e.perturb);
    protocol.trials = e.trials > 0 ? e.trials : (e.perturb.empty() ? 1 : 10);
    protocol.seed = e.seed;
    if (!out_dir.empty())
        aam::cli::makeOutputFolder(out_dir);
    const auto built = std::chrono::steady_clock::now();
    aam::fit::Fitting fitting = aam::fit::makeFitting(model, e.solver, e.channels);
    if (e.shape3d_weight >= 0)
        aam::fit::setShape3dWeight(fitting, model, e.model_path, e.shape3d_weight);
    const double build_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - built).count();
    protocol.options = fitting.options;
    if (e.lost_residual > 0)
        protocol.options.lost_residual = e.lost_residual;
    std::optional<aam::fit::PointRegressor> refiner;
    if (!e.refine.empty()) {
        const std::vector<aam::AnnotatedImage> learnt = aam::readDataset(e.refine, true);
        refiner = aam::fit::trainRefiner(learnt, model);
        protocol.regressor = &*refiner;
        // A photo the regressor learnt from is no held-out measure: say so, still measure it.
        const auto seen = std::count_if(set.begin(), set.end(), [&](const aam::AnnotatedImage& a) {
            return std::any_of(learnt.begin(), learnt.end(), [&](const aam::AnnotatedImage& l) { return l.name == a.name; });
        });
        if (seen > 0)
            std::fprintf(stderr, "aam evaluate: note: %ld of the photos evaluated are among the --refine photos\n",
                         long(seen));
    }
    const bool show_progress = !json && ::isatty(STDERR_FILENO);
    const fit::Evaluation ev = fit::evaluateFits(fitting.fm, set, protocol, [&](int done, int total) {
        if (show_progress)
            std::fprintf(stderr, "\rfitted %d of %d photos", done, total);
    });
    if (show_progress)
        std::fprintf(stderr, "\n");
    const double n = double(ev.fits.size());
    if (!out_dir.empty()) {
        const std::string title = "fits from " + (e.init == "auto" ? std::string("automatic initialisation")
                                                                   : e.init + (e.perturb.empty() ? "" : " " + e.perturb));
        aam::writePng((std::filesystem::path(out_dir) / "ced.png").string(),
                      fit::cedPlot(ev.normalisedErrors(), 0.05, title));
        aam::writeFileAtomic((std::filesystem::path(out_dir) / "ced.csv").string(), fit::cedCsv(ev.normalisedErrors()));
    }
    const nlohmann::json summary = {
        {"fits", ev.fits.size()},
        {"mean_error_px", ev.meanErrorPx()},
        {"model_limit_px", ev.meanModelLimitPx()},
        {"shape3d_limit_px", ev.meanShape3dLimitPx() < 0 ? nlohmann::json() : nlohmann::json(ev.meanShape3dLimitPx())},
        {"mirror_yaw_deg", ev.meanMirrorYawDeg() < 0 ? nlohmann::json() : nlohmann::json(ev.meanMirrorYawDeg())},
        {"mirror_roll_deg", ev.meanMirrorRollDeg() < 0 ? nlohmann::json() : nlohmann::json(ev.meanMirrorRollDeg())},
        {"mean_error_normalised", ev.meanErrorNormalised()},
        {"converged_share", ev.shareWithin(0.05)},
        {"verdict_converged_share", ev.shareJudgedConverged()},
        {"median_ms", ev.medianMs()},
        {"worst_ms", ev.worstMs()},
        {"median_residual", ev.medianResidual()},
        {"worst_residual", ev.worstResidual()},
        {"lost_residual", protocol.options.lost_residual},
        {"fit_model_build_ms", build_ms},
        {"step_ms_per_fit",
         {{"warp", ev.steps.warp / n}, {"error", ev.steps.error / n}, {"solve", ev.steps.solve / n},
          {"update", ev.steps.update / n}, {"shape3d", ev.steps.shape3d / n}}},
        {"shape3d_weight", protocol.options.shape3d_weight},
        {"solver", e.solver},
        {"channels", e.channels},
        {"init", e.init},
        {"perturb", e.perturb},
        {"trials", protocol.trials},
        {"seed", e.seed},
        {"refined", refiner.has_value()}};
    if (json) {
        nlohmann::json rows = nlohmann::json::array();
        for (const auto& f : ev.fits)
            rows.push_back(trialJson(f));
        std::cout << nlohmann::json{{"summary", summary}, {"fits", rows}}.dump(2) << "\n";
        return 0;
    }
    std::printf("%-20s %5s %10s %10s %10s %10s %6s %s\n", "photo", "trial", "error px", "normalised", "limit px", "ms",
                "iters", "verdict");
    for (const auto& f : ev.fits)
        std::printf("%-20s %5d %10.3f %10.4f %10.3f %10.2f %6d %s\n", f.image.c_str(), f.trial, f.error_px,
                    f.error_normalised, f.model_limit_px, f.milliseconds, f.iterations,
                    f.converged ? "converged" : "lost");
    std::printf("\n%zu fits (%s, %s%s): mean error %.3f px (the model's shapes reach the marks within %.3f px), "
                "%.4f of the eye distance; %.1f%% within 0.05, %.1f%% judged converged; %.2f ms median, %.2f ms "
                "worst a fit\n",
                ev.fits.size(), e.solver.c_str(), e.channels.c_str(), refiner ? ", points refined" : "",
                ev.meanErrorPx(), ev.meanModelLimitPx(),
                ev.meanErrorNormalised(), 100 * ev.shareWithin(0.05), 100 * ev.shareJudgedConverged(), ev.medianMs(),
                ev.worstMs());
    if (ev.meanShape3dLimitPx() >= 0)
        std::printf("its 3D shape's projections reach the marks within %.3f px (%+.3f px from the 2D shapes'); the "
                    "marks mirrored turn and roll the other way within %.2f and %.2f degrees\n",
                    ev.meanShape3dLimitPx(), ev.meanShape3dLimitPx() - ev.meanModelLimitPx(), ev.meanMirrorYawDeg(),
                    ev.meanMirrorRollDeg());
    std::printf("residual: median %.3f, worst %.3f (lost beyond %.3f)\n", ev.medianResidual(), ev.worstResidual(),
                protocol.options.lost_residual);
    std::printf("time a fit: warp %.2f, error image %.2f, solve %.2f, update %.2f ms; the rest is the pyramid%s\n",
                ev.steps.warp / n, ev.steps.error / n, ev.steps.solve / n, ev.steps.update / n,
                e.init == "auto" ? " and the search" : "");
    if (protocol.options.shape3d_weight > 0 && !model.shape3d.empty())
        std::printf("2D+3D constraint: weight %g, %.3f ms a fit of the solve's time\n", protocol.options.shape3d_weight,
                    ev.steps.shape3d / n);
    return 0;
}

aam::cli::CommandSetup evaluateSetup = [](CLI::App& app) {
    struct Args {
        std::string model, out_dir;
        std::vector<std::string> folders;
        bool json = false, fit = false;
        FitEvaluation fitting;
    };
    auto args = std::make_shared<Args>();
    app.add_option("model", args->model, "model file")->required();
    app.add_flag("--fit", args->fit, "fit each photo instead of projecting its marks, and compare with them");
    app.add_option("--init", args->fitting.init,
                   "with --fit: start from the marks' box (box), find the face (auto), or from a converged fit "
                   "moved by --perturb, at the finest level (track: the next frame of a video)")
        ->check(CLI::IsMember({"box", "auto", "track"}));
    app.add_option("--perturb", args->fitting.perturb,
                   "with --fit: move the box by up to SHIFT of its size, scale it by up to SCALE, rotate it by up "
                   "to DEGREES (e.g. 0.05,0.05,5)");
    app.add_option("--trials", args->fitting.trials, "with --fit: starts per photo (default 10 with --perturb)")
        ->check(CLI::Range(1, 1000));
    app.add_option("--seed", args->fitting.seed, "with --fit: seed of the perturbations");
    app.add_option("--solver", args->fitting.solver, "with --fit: project-out or simultaneous")
        ->check(CLI::IsMember({"project-out", "simultaneous"}));
    app.add_option("--channels", args->fitting.channels, "with --fit: luminance or all (colour models)")
        ->check(CLI::IsMember({"luminance", "all"}));
    app.add_option("--lost-residual", args->fitting.lost_residual,
                   "with --fit: judge a fit lost beyond this residual (default 0.35)")
        ->check(CLI::Range(0.0, 10.0));
    app.add_option("--refine", args->fitting.refine,
                   "with --fit: refine each fit's points by a point regressor trained on the marked photos in this "
                   "folder (repeatable; e.g. the model's training photos)")
        ->expected(1)
        ->check(CLI::ExistingDirectory);
    app.add_option("--shape3d-weight", args->fitting.shape3d_weight,
                   std::string("with --fit: ") + aam::fit::kShape3dWeightHelp)
        ->check(CLI::Range(0.0, 100.0));
    app.add_option("--eyes", args->fitting.eyes,
                   "with --fit: the eyes' points A-B,C-D (0-based) for the normalised error (default by scheme)");
    app.add_option("folders", args->folders, "folders of annotated photos (e.g. held out of training)")
        ->required()
        ->check(CLI::ExistingDirectory);
    app.add_option("--out", args->out_dir, "write each photo's side-by-side rebuild (PNG) here");
    app.add_flag("--json", args->json, "print one JSON object");
    return [args] {
        aam::AamModel model = aam::loadModel(args->model);
        args->fitting.model_path = args->model;
        auto set = aam::readDataset(args->folders, true);
        if (args->fit)
            return evaluateFits(model, set, args->fitting, args->out_dir, args->json);
        if (!args->out_dir.empty())
            std::filesystem::create_directories(args->out_dir);
        nlohmann::json rows = nlohmann::json::array();
        double sum_psnr = 0, sum_shape = 0, sum_sq_texture = 0;
        if (!args->json)
            std::printf("%-24s %12s %12s %10s\n", "photo", "shape px", "texture RMS", "PSNR dB");
        for (const auto& a : set) {
            cv::Mat photo = aam::loadImage(a.image_path, model.channels);
            aam::Projection p = aam::project(model, photo, a.points);
            if (!args->out_dir.empty())
                aam::writePng((std::filesystem::path(args->out_dir) / (a.name + ".png")).string(),
                              aam::sideBySide(photo, p.rebuilt));
            rows.push_back(projectionJson(a.name, p));
            sum_psnr += p.psnr_db;
            sum_shape += p.shape_rms_px;
            sum_sq_texture += p.texture_rms * p.texture_rms;
            if (!args->json)
                std::printf("%-24s %12.3f %12.3f %10.2f\n", a.name.c_str(), p.shape_rms_px, p.texture_rms, p.psnr_db);
        }
        const double n = double(set.size());
        if (args->json) {
            std::cout << nlohmann::json{{"photos", rows},
                                        {"mean_psnr_db", sum_psnr / n},
                                        {"mean_shape_rms_px", sum_shape / n},
                                        {"texture_rms", std::sqrt(sum_sq_texture / n)}}
                             .dump(2)
                      << "\n";
        } else {
            std::printf("%-24s %12.3f %12.3f %10.2f\n", "mean", sum_shape / n, std::sqrt(sum_sq_texture / n),
                        sum_psnr / n);
        }
        return 0;
    };
};

AAM_COMMAND(30, "project", "put an annotated photo through the model and rebuild it", projectSetup);
AAM_COMMAND(31, "evaluate", "project (or --fit) every annotated photo in folders and summarise the errors", evaluateSetup);

}  // namespace
