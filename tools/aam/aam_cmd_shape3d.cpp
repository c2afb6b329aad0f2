// aam shape3d LANDMARKS.txt... [--model M.aam] [--modes K] [--report F.json] [--plot F.png]
//             [--heldout DIR]
// A 3D shape of the person from the tracked points of videos (aam-track --landmarks-out): the
// reprojection error, whether the views pin the depth, the head's yaw, pitch and roll over the
// frames (a plot), and how close the 3D shape's projections come to held-out marked frames.
// docs/pose3d.md.
#include "commands.h"

#include "aam_model.h"
#include "error.h"
#include "file_io.h"
#include "image_io.h"
#include "shape3d.h"

#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <filesystem>
#include <iostream>
#include <map>

namespace {

namespace p3 = aam::pose3d;

// Yaw, pitch and roll over the frames, in degrees.
cv::Mat anglePlot(const std::vector<long>& frames, const std::vector<p3::Angles>& angles, const std::string& title)
{
    const int W = 900, H = 420, L = 60, R = 20, T = 40, B = 40;
    cv::Mat img(H, W, CV_8UC3, cv::Scalar(255, 255, 255));
    const double last = frames.empty() ? 1.0 : std::max<double>(1.0, double(frames.back()));
    auto X = [&](double f) { return L + int(f / last * (W - L - R)); };
    auto Y = [&](double d) { return T + int((45.0 - d) / 90.0 * (H - T - B)); };
    for (int d = -45; d <= 45; d += 15) {
        cv::line(img, {L, Y(d)}, {W - R, Y(d)}, d == 0 ? cv::Scalar(150, 150, 150) : cv::Scalar(230, 230, 230));
        cv::putText(img, std::to_string(d), {L - 34, Y(d) + 4}, cv::FONT_HERSHEY_SIMPLEX, 0.4, {0, 0, 0});
    }
    const cv::Scalar colours[3] = {{220, 40, 40}, {30, 140, 40}, {30, 80, 220}};
    const char* names[3] = {"yaw", "pitch", "roll"};
    for (int a = 0; a < 3; ++a) {
        for (std::size_t i = 1; i < frames.size(); ++i) {
            auto value = [&](std::size_t k) { return a == 0 ? angles[k].yaw : a == 1 ? angles[k].pitch : angles[k].roll; };
            if (frames[i] - frames[i - 1] > 3)
                continue;  // a gap where the face was lost
            cv::line(img, {X(double(frames[i - 1])), Y(value(i - 1))}, {X(double(frames[i])), Y(value(i))}, colours[a], 1,
                     cv::LINE_AA);
        }
        cv::putText(img, names[a], {L + 10 + 70 * a, T - 12}, cv::FONT_HERSHEY_SIMPLEX, 0.5, colours[a], 1, cv::LINE_AA);
    }
    cv::putText(img, title, {L + 240, T - 12}, cv::FONT_HERSHEY_SIMPLEX, 0.45, {0, 0, 0}, 1, cv::LINE_AA);
    cv::putText(img, "degrees", {4, T - 12}, cv::FONT_HERSHEY_SIMPLEX, 0.4, {0, 0, 0});
    cv::putText(img, "frame", {W / 2, H - 12}, cv::FONT_HERSHEY_SIMPLEX, 0.4, {0, 0, 0});
    return img;
}

nlohmann::json points3(const p3::Points3& p)
{
    nlohmann::json a = nlohmann::json::array();
    for (int k = 0; k < p.cols(); ++k)
        a.push_back({p(0, k), p(1, k), p(2, k)});
    return a;
}

aam::cli::CommandSetup shape3dSetup = [](CLI::App& app) {
    struct Args {
        std::vector<std::string> landmarks;
        std::string model, report, plot, heldout;
        int modes = 3;
        double depth_prior = aam::pose3d::RecoveryOptions{}.depth_prior;
    };
    auto args = std::make_shared<Args>();
    app.add_option("landmarks", args->landmarks, "aam-track --landmarks-out files (their tracked frames are the views)")
        ->required()
        ->check(CLI::ExistingFile);
    app.add_option("--model", args->model, "the 2D model whose mean shape gives the left-right point pairs");
    app.add_option("--modes", args->modes, "non-rigid modes of the 3D shape")->capture_default_str()->check(CLI::Range(0, 12));
    app.add_option("--depth-prior", args->depth_prior,
                   "strength of the prior on the face's depth against the views' evidence (docs/pose3d.md; off or 0: "
                   "the views alone)")
        ->capture_default_str()
        ->transform(CLI::Transformer(std::map<std::string, std::string>{{"off", "0"}}))
        ->check(CLI::Range(0.0, 100.0));
    app.add_option("--report", args->report, "JSON: the 3D mean shape, modes, point pairs and every frame's angles");
    app.add_option("--plot", args->plot, "PNG: yaw, pitch and roll over the frames");
    app.add_option("--heldout", args->heldout, "a folder of marked frames (.pts): the 3D shape's projections against them")
        ->check(CLI::ExistingDirectory);
    return [args] {
        std::vector<aam::Shape> views;
        std::vector<long> frames;
        for (const std::string& file : args->landmarks) {
            const p3::TrackedPoints t = p3::readTrackedLandmarks(file);
            views.insert(views.end(), t.points.begin(), t.points.end());
            frames.insert(frames.end(), t.frame.begin(), t.frame.end());
        }
        if (views.empty())
            aam::fail(args->landmarks[0] + ": no tracked frame");
        const aam::Shape symmetric = args->model.empty() ? views[0] : aam::loadModel(args->model).frame.mean_shape;
        if (aam::pointCount(symmetric) != aam::pointCount(views[0]))
            aam::fail(args->model + ": the model has " + std::to_string(aam::pointCount(symmetric)) +
                      " points, the tracked frames " + std::to_string(aam::pointCount(views[0])));
        std::cerr << "recovering a 3D shape from " << views.size() << " views...\n";
        p3::RecoveryOptions options;
        options.modes = args->modes;
        options.depth_prior = args->depth_prior;
        const p3::Recovery r = p3::recoverShape3d(views, p3::mirrorPairs(symmetric), options);
        std::vector<p3::Angles> angles;
        double lo[3] = {1e9, 1e9, 1e9}, hi[3] = {-1e9, -1e9, -1e9};
        for (const p3::View& v : r.views) {
            const p3::Angles a = p3::anglesOf(v.rotation);
            angles.push_back(a);
            const double x[3] = {a.yaw, a.pitch, a.roll};
            for (int i = 0; i < 3; ++i)
                lo[i] = std::min(lo[i], x[i]), hi[i] = std::max(hi[i], x[i]);
        }
        const double width = r.shape.mean.row(0).maxCoeff() - r.shape.mean.row(0).minCoeff();
        const double depth = r.shape.mean.row(2).maxCoeff() - r.shape.mean.row(2).minCoeff();
        std::printf("%zu views, %d points, %d modes: reprojection %.2f px (rigid %.2f px)\n", views.size(),
                    r.shape.pointCount(), int(r.shape.modes.size()), r.rms_px, r.rigid_rms_px);
        std::printf("mean shape %s\n", r.symmetric ? "held left-right symmetric"
                                                  : "not symmetric (the views did not take a symmetric one)");
        std::printf("depth %.2f of the face's width; depth condition %.3f%s\n", depth / width, r.depth_condition,
                    r.depth_condition < 0.05 ? " (little turn in these views: the depth is not pinned by them)" : "");
        std::printf("%s\n", p3::depthPriorSummary(r, args->depth_prior).c_str());
        std::printf("yaw %.1f..%.1f, pitch %.1f..%.1f, roll %.1f..%.1f degrees\n", lo[0], hi[0], lo[1], hi[1], lo[2], hi[2]);
        if (!args->heldout.empty()) {
            double sum = 0, mirror_yaw = 0, mirror_roll = 0, yaw_sum = 0;
            int count = 0;
            for (const auto& e : std::filesystem::directory_iterator(args->heldout)) {
                if (e.path().extension() != ".pts")
                    continue;
                const aam::Shape marks = aam::readPts(e.path().string());
                const p3::View v = p3::fitView(r.shape, marks);
                sum += v.rms_px * v.rms_px;
                ++count;
                const p3::MirrorCheck mirror = p3::mirrorCheck(r.shape, marks, v);
                mirror_yaw += mirror.yaw_deg, mirror_roll += mirror.roll_deg;
                yaw_sum += p3::anglesOf(v.rotation).yaw;
            }
            if (count == 0)
                aam::fail(args->heldout + ": no .pts file");
            std::printf("held-out marks (%d frames): the 3D shape's nearest projection is %.2f px from them; mean yaw "
                        "%.1f degrees; mirrored, yaw and roll come out opposite within %.2f and %.2f degrees on average\n",
                        count, std::sqrt(sum / count), yaw_sum / count, mirror_yaw / count, mirror_roll / count);
        }
        if (!args->plot.empty()) {
            aam::writePng(args->plot, anglePlot(frames, angles, std::to_string(views.size()) + " views"));
            std::printf("picture written: %s\n", args->plot.c_str());
        }
        if (!args->report.empty()) {
            nlohmann::json j;
            j["views"] = views.size();
            j["reprojection_px"] = r.rms_px;
            j["rigid_reprojection_px"] = r.rigid_rms_px;
            j["depth_condition"] = r.depth_condition;
            j["depth_prior"] = {{"strength", args->depth_prior},
                                {"views_alone_depth_over_width", r.data_depth_ratio},
                                {"depth_scale", r.depth_scale},
                                {"distinct_views", r.distinct_views}};
            j["mean"] = points3(r.shape.mean);
            j["modes"] = nlohmann::json::array();
            for (std::size_t k = 0; k < r.shape.modes.size(); ++k)
                j["modes"].push_back({{"sd", r.shape.mode_sd[Eigen::Index(k)]}, {"points", points3(r.shape.modes[k])}});
            j["mirror"] = r.shape.mirror;
            j["frames"] = nlohmann::json::array();
            for (std::size_t f = 0; f < r.views.size(); ++f)
                j["frames"].push_back({{"frame", frames[f]},
                                       {"yaw", angles[f].yaw},
                                       {"pitch", angles[f].pitch},
                                       {"roll", angles[f].roll},
                                       {"scale", r.views[f].scale},
                                       {"rms_px", r.views[f].rms_px}});
            aam::writeFileAtomic(args->report, j.dump(1) + "\n");
            std::printf("report written: %s\n", args->report.c_str());
        }
        return 0;
    };
};

AAM_COMMAND(45, "shape3d", "a 3D shape and head pose from tracked points (aam-track --landmarks-out)", shape3dSetup);

}  // namespace
