#include "render_bench.h"

#include "aam_model.h"
#include "dataset.h"
#include "exporter.h"
#include "float_renderer.h"
#include "opencv_baseline.h"
#include "trainer.h"

#include <opencv2/imgproc.hpp>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <unistd.h>

namespace aam::bench {

namespace {

using Clock = std::chrono::steady_clock;

// Times a desktop renderer, render(c, pose), on the runtime's sweep of c at size x size: the
// median and heap allocations a frame (one untimed warm-up frame first).
template <class Render>
Stats timeDesktop(const aam::AamModel& model, int size, int frames, Render render)
{
    const aam::Vec sd = model.appearanceSd();
    std::vector<float> sdf(sd.data(), sd.data() + sd.size());
    const auto params = sweep(model.appearanceModes(), sdf.data());
    const aam::Pose pose = aam::defaultPose(model, size, size);
    std::vector<double> us;
    long allocations = 0;
    for (int i = -1; i < frames; ++i) {
        const auto& c = params[std::size_t(i + frames) % params.size()];
        aam::Vec cv(model.appearanceModes());
        for (int j = 0; j < cv.size(); ++j)
            cv[j] = c[std::size_t(j)];
        const long before = allocationsSoFar();
        const auto t0 = Clock::now();
        render(cv, pose);
        const auto t1 = Clock::now();
        if (i >= 0) {
            allocations += allocationsSoFar() - before;
            us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
        }
    }
    Stats s = summarise(us);
    s.allocations = allocationsSoFar() < 0 ? -1.0 : double(allocations) / double(frames);
    return s;
}

double timeFloat(const aam::AamModel& model, int size, int frames)
{
    return timeDesktop(model, size, frames, [&](const aam::Vec& c, const aam::Pose& pose) {
               const cv::Mat img = aam::renderFloat(model, c, pose, size, size);
           }).median_us;
}

// The plain OpenCV way on the same c: back-projection, reference image, per-triangle warps,
// then (RGB565 rows) OpenCV's own conversion to 16 bits, as a program of that kind would do.
Stats timeOpenCv(const aam::bench::OpenCvBaseline& baseline, const aam::AamModel& model, int size,
                 aamrt::PixelFormat format, int frames)
{
    return timeDesktop(model, size, frames, [&](const aam::Vec& c, const aam::Pose& pose) {
        const cv::Mat img = baseline.render(c, pose, size, size);
        if (format == aamrt::PixelFormat::Rgb565) {
            cv::Mat packed;
            cv::cvtColor(img, packed, model.channels == 1 ? cv::COLOR_GRAY2BGR565 : cv::COLOR_RGB2BGR565);
        }
    });
}

std::size_t floatFileBytes(const aam::AamModel& model)
{
    const auto path = std::filesystem::temp_directory_path() / ("aam-bench-" + std::to_string(::getpid()) + ".aam");
    aam::saveModel(path.string(), model);
    const auto bytes = std::filesystem::file_size(path);
    std::filesystem::remove(path);
    return std::size_t(bytes);
}

}  // namespace

int benchFloat(const BenchOptions& o)
{
    std::vector<std::pair<std::string, aam::AamModel>> models;
    if (o.float_models.empty()) {
        std::fprintf(stderr, "aam-bench: training grey and colour models from %s/cootes/train\n", AAM_DATA_DIR);
        const auto images = aam::readDataset({std::string(AAM_DATA_DIR) + "/cootes/train"}, true);
        for (bool color : {false, true}) {
            aam::TrainOptions options;
            options.color = color;
            options.mesh_path = std::string(AAM_DATA_DIR) + "/cootes/triangles.txt";
            aam::TrainReport report;
            models.push_back({color ? "cootes colour dense" : "cootes grey dense", aam::train(images, options, report)});
        }
    } else {
        for (const std::string& path : o.float_models)
            models.push_back({std::filesystem::path(path).filename().string(), aam::loadModel(path)});
    }
    for (const auto& [name, model] : models) {
        Runtime rt;
        if (!openRuntime(aam::exportAamq(model), rt, name))
            return 1;
        describe(name, rt, floatFileBytes(model));
        printHeader();
        std::unique_ptr<aam::bench::OpenCvBaseline> baseline;
        if (model.frame.sampling == aam::Sampling::Dense)
            baseline = std::make_unique<aam::bench::OpenCvBaseline>(model);
        for (int size : kSizes) {
            const double float_us = timeFloat(model, size, o.float_frames);
            for (aamrt::PixelFormat f : kFormats) {
                const Stats runtime = timeRuntime(rt, size, f, o.frames);
                if (baseline) {
                    const Stats opencv = timeOpenCv(*baseline, model, size, f, o.float_frames);
                    printRow(name, size, f, runtime, float_us, &opencv);
                } else {
                    printRow(name, size, f, runtime, float_us);
                }
            }
        }
    }
    return 0;
}

}  // namespace aam::bench
