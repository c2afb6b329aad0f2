// aam project MODEL IMAGE POINTS [--json] [-o SIDE_BY_SIDE.png]
// aam evaluate MODEL DIR... [--json] [--out DIR]
#include "commands.h"

#include "dataset.h"
#include "error.h"
#include "image_io.h"
#include "landmarks.h"
#include "params.h"
#include "projection.h"

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>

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

aam::cli::CommandSetup evaluateSetup = [](CLI::App& app) {
    struct Args {
        std::string model, out_dir;
        std::vector<std::string> folders;
        bool json = false;
    };
    auto args = std::make_shared<Args>();
    app.add_option("model", args->model, "model file")->required();
    app.add_option("folders", args->folders, "folders of annotated photos (e.g. held out of training)")
        ->required()
        ->check(CLI::ExistingDirectory);
    app.add_option("--out", args->out_dir, "write each photo's side-by-side rebuild (PNG) here");
    app.add_flag("--json", args->json, "print one JSON object");
    return [args] {
        aam::AamModel model = aam::loadModel(args->model);
        auto set = aam::readDataset(args->folders, true);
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
AAM_COMMAND(31, "evaluate", "project every annotated photo in folders and summarise the errors", evaluateSetup);

}  // namespace
