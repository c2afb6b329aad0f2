// aam render MODEL --params c1,c2,... | --params-file F -o OUT.png [--size WxH]
#include "commands.h"

#include "error.h"
#include "image_io.h"
#include "params.h"
#include "float_renderer.h"

#include <cstdio>
#include <filesystem>
#include <iostream>

namespace {

void parseSize(const std::string& text, int& width, int& height)
{
    int used = 0;
    if (std::sscanf(text.c_str(), "%dx%d%n", &width, &height, &used) != 2 || used != int(text.size()) || width < 1 ||
        height < 1 || width > 16384 || height > 16384)
        aam::fail("--size must be WxH (e.g. 240x240), got '" + text + "'");
}

// With several parameter lines, OUT names a folder (000001.png, ...) or holds a %d pattern.
std::string framePath(const std::string& out, std::size_t index, std::size_t count)
{
    if (count == 1)
        return out;
    char name[32];
    std::snprintf(name, sizeof name, "%06zu.png", index + 1);
    return (std::filesystem::path(out) / name).string();
}

aam::cli::CommandSetup renderSetup = [](CLI::App& app) {
    struct Args {
        std::string model, params, params_file, output, size = "240x240";
    };
    auto args = std::make_shared<Args>();
    app.add_option("model", args->model, "model file")->required();
    auto* inline_params = app.add_option("--params", args->params, "appearance parameters c1,c2,... (missing ones are 0)");
    app.add_option("--params-file", args->params_file,
                   "file with one parameter vector a line; several lines render OUT/000001.png, ...")
        ->excludes(inline_params);
    app.add_option("-o,--output", args->output, "PNG to write (a folder for several lines)")->required();
    app.add_option("--size", args->size, "output size WxH")->capture_default_str();
    return [args] {
        int width = 0, height = 0;
        parseSize(args->size, width, height);
        aam::AamModel model = aam::loadModel(args->model);
        std::vector<aam::Vec> lines;
        if (!args->params_file.empty())
            lines = aam::readParamsFile(args->params_file);
        else
            lines.push_back(aam::parseParams(args->params, "--params"));
        if (lines.empty())
            aam::failAt(args->params_file, 0, "no parameter lines");
        if (lines.size() > 1)
            std::filesystem::create_directories(args->output);
        const aam::Pose pose = aam::defaultPose(model, width, height);
        for (std::size_t i = 0; i < lines.size(); ++i) {
            aam::Vec c = aam::Vec::Zero(model.appearanceModes());
            if (lines[i].size() > c.size())
                aam::fail("line " + std::to_string(i + 1) + " has " + std::to_string(lines[i].size()) +
                          " values but the model has " + std::to_string(c.size()) + " appearance parameters");
            c.head(lines[i].size()) = lines[i];
            aam::writePng(framePath(args->output, i, lines.size()), aam::renderFloat(model, c, pose, width, height));
        }
        std::cout << "rendered " << lines.size() << " frame" << (lines.size() == 1 ? "" : "s") << " to "
                  << args->output << "\n";
        return 0;
    };
};

AAM_COMMAND(40, "render", "render appearance parameters with the float reference renderer", renderSetup);

}  // namespace
