// aam train DIR... -o MODEL [--report FILE.json] [--sheets DIR] [--3d [--3d-from LANDMARKS.txt]...]
// [options]
#include "commands.h"
#include "shape3d_options.h"

#include "dataset.h"
#include "error.h"
#include "file_io.h"
#include "expression_apart.h"
#include "model3d.h"
#include "report.h"
#include "sheets.h"
#include "sheets3d.h"
#include "trainer.h"

#include <filesystem>
#include <iostream>
#include <map>

namespace {

struct TrainArgs {
    std::vector<std::string> folders;
    std::string output, report_path, sheets_dir, sampling = "dense";
    aam::TrainOptions options;
    bool quiet = false;
    bool with_3d = false;
    std::vector<std::string> tracked_3d;  // aam-track --landmarks-out files
    aam::cli::Shape3dTuning tuning_3d;
};

aam::Sampling parseSampling(const std::string& text, int& rounds)
{
    if (text == "dense")
        return aam::Sampling::Dense;
    const std::string prefix = "subdivide:";
    if (text.rfind(prefix, 0) == 0) {
        try {
            std::size_t used = 0;
            rounds = std::stoi(text.substr(prefix.size()), &used);
            if (used == text.size() - prefix.size())
                return aam::Sampling::Subdivide;
        } catch (const std::exception&) {
        }
    }
    aam::fail("--sampling must be 'dense' or 'subdivide:K' (K rounds), got '" + text + "'");
}

void addModeOptions(CLI::App& app, const std::string& kind, aam::ModeChoice& choice)
{
    app.add_option("--" + kind + "-variance", choice.share,
                   "share of the " + kind + " variance the kept modes explain (the paper used about 0.9)")
        ->check(CLI::Range(0.01, 1.0))
        ->capture_default_str();
    app.add_option("--" + kind + "-modes", choice.count, "keep this many " + kind + " modes instead of a share")
        ->check(CLI::PositiveNumber);
}

// Every output must be writable before training starts: a report or sheets folder that cannot
// be written would otherwise fail only after the model was written.
void checkOutputs(const TrainArgs& args)
{
    aam::checkWritable(args.output);
    if (!args.report_path.empty())
        aam::checkWritable(args.report_path);
    if (!args.sheets_dir.empty()) {
        std::error_code error;
        std::filesystem::create_directories(args.sheets_dir, error);
        if (error)
            aam::failAt(args.sheets_dir, 0, "cannot create the folder: " + error.message());
        aam::checkWritable((std::filesystem::path(args.sheets_dir) / "mean.png").string());
    }
}

// The 3D shape's views (docs/pose3d.md): the training photos' marks and the tracked videos'
// points, read and checked before the training, so that a file that cannot be views is refused
// at once.
std::vector<aam::pose3d::ViewSource> viewsFor3d(const TrainArgs& args, const std::vector<aam::AnnotatedImage>& images)
{
    std::vector<aam::pose3d::ViewSource> sources{{"training photos", {}}};
    for (const auto& image : images)
        sources[0].views.push_back(image.points);
    for (const std::string& path : args.tracked_3d)
        sources.push_back(aam::pose3d::trackedSource(path, aam::pointCount(images.at(0).points)));
    return sources;
}

aam::Shape3dModel shape3dOf(const TrainArgs& args, const aam::AamModel& model,
                            const std::vector<aam::pose3d::ViewSource>& sources, const aam::Progress& progress)
{
    if (!args.quiet) {
        std::size_t views = 0;
        for (const auto& s : sources)
            views += s.views.size();
        std::cerr << "  3D shape from " << views << " views...\n";
    }
    aam::pose3d::RecoveryOptions options;
    options.modes = args.tuning_3d.modes;
    options.progress = progress;
    options.depth_prior = args.tuning_3d.depth_prior;
    aam::pose3d::Recovery recovery;
    aam::Shape3dModel shape = aam::pose3d::buildShape3dModel(model, sources, options, &recovery);
    shape.fit_weight = args.tuning_3d.fit_weight;
    std::cout << aam::shape3dSummary(shape) << "    " << aam::pose3d::depthPriorSummary(recovery, options.depth_prior)
              << "\n";
    return shape;
}

// c's slopes with the head's angles over the training photos (their marks in training order).
void learnExpressionApart(aam::AamModel& model, const std::vector<aam::Shape>& marks)
{
    const aam::pose3d::CByAngles apart = aam::pose3d::fitCByAngles(model, marks);
    model.shape3d.c_per_degree = apart.per_degree;
    std::cout << "    " << aam::pose3d::describe(apart) << "\n";
}

int runTrain(const TrainArgs& args)
{
    checkOutputs(args);
    aam::TrainOptions options = args.options;
    options.sampling = parseSampling(args.sampling, options.subdivisions);
    auto images = aam::readDataset(args.folders, args.quiet);
    const std::vector<aam::pose3d::ViewSource> views_3d = args.with_3d ? viewsFor3d(args, images)
                                                                       : std::vector<aam::pose3d::ViewSource>{};
    if (!args.quiet)
        std::cerr << "training on " << images.size() << " annotated photos\n";
    int last_percent = -1;
    std::string last_stage;
    aam::Progress progress = [&](const std::string& stage, int done, int total) {
        if (args.quiet)
            return;
        if (total == 0) {
            std::cerr << "  " << stage << "...\n";
            return;
        }
        int percent = 100 * done / total;
        if (stage != last_stage || percent / 10 != last_percent / 10 || done == total) {
            std::cerr << "\r  " << stage << " " << done << "/" << total << " (" << percent << "%)"
                      << (done == total ? "\n" : "") << std::flush;
            last_percent = percent;
            last_stage = stage;
        }
    };
    aam::TrainReport report;
    aam::AamModel model = aam::train(images, options, report, progress);
    if (args.with_3d) {
        model.shape3d = shape3dOf(args, model, views_3d, progress);
        learnExpressionApart(model, views_3d.at(0).views);
    }
    aam::saveModel(args.output, model);
    std::cout << aam::reportTable(model, report);
    std::cout << "model written to " << args.output << "\n";
    if (!args.report_path.empty()) {
        aam::writeFileAtomic(args.report_path, aam::reportJson(model, options, report).dump(2) + "\n");
        std::cout << "report written to " << args.report_path << "\n";
    }
    if (!args.sheets_dir.empty()) {
        if (!args.quiet)
            std::cerr << "  drawing mode sheets...\n";
        for (const auto& path : aam::writeSheets(model, args.sheets_dir))
            std::cout << "picture written to " << path << "\n";
        if (!model.shape3d.empty()) {
            if (!args.quiet)
                std::cerr << "  drawing the 3D shape and the turntable...\n";
            for (const auto& path : aam::pose3d::writeShape3dSheets(model, args.sheets_dir))
                std::cout << "picture written to " << path << "\n";
        }
    }
    return 0;
}

aam::cli::CommandSetup trainSetup = [](CLI::App& app) {
    auto args = std::make_shared<TrainArgs>();
    app.add_option("folders", args->folders, "folders of photos with a .pts or .asf beside each")
        ->required()
        ->check(CLI::ExistingDirectory);
    app.add_option("-o,--output", args->output, "model file to write")->required();
    app.add_option("--report", args->report_path, "write the training report as JSON here");
    app.add_option("--sheets", args->sheets_dir, "write the mean face, mode sheets and variance plot (PNG) here");
    app.add_option("--sampling", args->sampling, "dense (every reference pixel) or subdivide:K (K rounds)")
        ->capture_default_str();
    app.add_flag("--color,--colour", args->options.color, "colour (RGB) model instead of grey levels");
    app.add_option("--face-width", args->options.face_width, "width of the mean face in the reference frame, pixels")
        ->capture_default_str();
    app.add_option("--mesh", args->options.mesh_path, "triangle mesh file (default: Delaunay of the mean shape)")
        ->check(CLI::ExistingFile);
    addModeOptions(app, "shape", args->options.shape_modes);
    addModeOptions(app, "texture", args->options.texture_modes);
    addModeOptions(app, "appearance", args->options.appearance_modes);
    app.add_option("--procrustes-tolerance", args->options.procrustes_tolerance,
                   "stop aligning when the mean shape moves less than this (unit-size shapes)")
        ->capture_default_str();
    app.add_option("--photometric-tolerance", args->options.photometric_tolerance,
                   "stop normalising when the mean texture changes less than this (RMS)")
        ->capture_default_str();
    auto* with_3d = app.add_flag("--3d", args->with_3d,
                                 "store a 3D shape of the face, from the training photos' marks (docs/pose3d.md)");
    app.add_option("--3d-from", args->tracked_3d,
                   "add the tracked frames of a video as views of the 3D shape (aam-track --landmarks-out; repeatable)")
        ->check(CLI::ExistingFile)
        ->allow_extra_args(false)  // one file an occurrence: a folder after it stays a folder to train on
        ->needs(with_3d);
    aam::cli::addShape3dTuning(app, with_3d, args->tuning_3d,
                               "off by default: with a few photos' texture it loses frames, docs/fitting.md");
    app.add_flag("-q,--quiet", args->quiet, "no progress on stderr");
    return [args] { return runTrain(*args); };
};

AAM_COMMAND(10, "train", "train a model from folders of annotated photos", trainSetup);

}  // namespace
