// aam-bench: per-frame time of the fixed-point runtime (median, p99, frames per second) and its
// heap allocations per frame at 128x128, 240x240 and 480x480 in RGB565 and RGB888, for grey and
// colour models, with arena and model sizes; on the desktop also, in the same process and on the
// same c, the float reference renderer (renderFloat) and the plain OpenCV way (cv::PCA and one
// cv::warpAffine per triangle, tools/bench/opencv_baseline.h), each with its ratio.
//
//   aam-bench                          train grey and colour models from the bundled photos (desktop)
//   aam-bench --model a.aam ...        float models (exported in-process; desktop)
//   aam-bench --aamq a.aamq ...        quantized models only, no float ratio (also on the board)
//   --frames N (runtime frames per case, default 400), --float-frames N (default 15)
//   --no-avx512 (x86-64: stop at AVX2), --no-avx2 (the SSE2 kernels even on a CPU with AVX2),
//   --no-simd (the portable code)
#include "aamq_file.h"
#include "aamrt/model.h"
#include "aamrt/renderer.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <memory>
#include <string>
#include <vector>

#ifdef AAM_BENCH_COUNT_ALLOCATIONS
#include "alloc_counter.h"
#endif

#ifdef AAM_BENCH_FLOAT
#include "aam_model.h"
#include "dataset.h"
#include "exporter.h"
#include "opencv_baseline.h"
#include "float_renderer.h"

#include <opencv2/imgproc.hpp>
#include "trainer.h"

#include <filesystem>
#include <unistd.h>
#endif

namespace {

using Clock = std::chrono::steady_clock;

struct Stats {
    double median_us = 0, p99_us = 0, fps = 0;
    double allocations = -1;  // heap allocations per frame; -1: not counted (sanitizer build)
};

// Heap allocations so far (-1 when this build does not count them).
long allocationsSoFar()
{
#ifdef AAM_BENCH_COUNT_ALLOCATIONS
    return aam::alloc::count();
#else
    return -1;
#endif
}

Stats summarise(std::vector<double>& us)
{
    std::sort(us.begin(), us.end());
    Stats s;
    s.median_us = us[us.size() / 2];
    s.p99_us = us[std::min(us.size() - 1, std::size_t(double(us.size()) * 0.99))];
    // Frames per second of a steady loop at the median time: on a shared machine the mean is
    // dominated by preemptions (see p99), which the device does not have.
    s.fps = 1e6 / s.median_us;
    return s;
}

using aamrt::host::AlignedBuffer;
AlignedBuffer aligned(std::size_t bytes) { return aamrt::host::allocateAligned(bytes); }

// Parameter vectors the frames cycle through: every mode from -3 to +3 sd.
std::vector<std::vector<float>> sweep(int modes, const float* sd)
{
    std::vector<std::vector<float>> out;
    for (int j = 0; j < modes; ++j)
        for (int k = -3; k <= 3; ++k) {
            std::vector<float> c(std::size_t(modes), 0.0f);
            c[std::size_t(j)] = float(k) * sd[j];
            for (int i = 0; i < modes; ++i)  // and a little of every other mode, like real input
                if (i != j)
                    c[std::size_t(i)] = 0.3f * sd[i] * float(((i + k) % 3) - 1);
            out.push_back(c);
        }
    return out;
}

using Runtime = aamrt::host::HostedModel;

aamrt::Renderer::Simd g_simd = aamrt::Renderer::Simd::Widest;  // --no-avx512, --no-avx2, --no-simd

bool openRuntime(const std::vector<std::uint8_t>& bytes, Runtime& rt, const std::string& name)
{
    rt.renderer.setSimd(g_simd);
    char error[320];
    if (!aamrt::host::loadAamqBytes(bytes.data(), bytes.size(), aamrt::host::HostedUse::Render, rt, error, sizeof error)) {
        std::fprintf(stderr, "aam-bench: %s: %s\n", name.c_str(), error);
        return false;
    }
    return true;
}

// --light: every frame drawn in another light (an avatar stream's, docs/avatar-stream.md "Light").
bool g_light = false;
const aamrt::Light kBenchLight = {{0.9f, 1.05f, 0.95f}, {-12.0f, 4.0f, 9.0f}};

Stats timeRuntime(Runtime& rt, int size, aamrt::PixelFormat format, int frames)
{
    std::vector<float> sd(std::size_t(rt.model.modeCount()));
    for (int j = 0; j < rt.model.modeCount(); ++j)
        sd[std::size_t(j)] = rt.model.modeSd(j);
    const auto params = sweep(rt.model.modeCount(), sd.data());
    const int stride = size * aamrt::bytesPerPixel(format);
    AlignedBuffer pixels = aligned(std::size_t(stride) * size);
    const aamrt::Frame frame{pixels.get(), size, size, stride, format};
    const aamrt::Pose pose = aamrt::defaultPose(rt.model, size, size);
    std::vector<double> us;
    us.reserve(std::size_t(frames));
    long allocations = 0;
    for (int i = -frames / 10; i < frames; ++i) {  // the first tenth warms caches, not counted
        const auto& c = params[std::size_t(i + frames) % params.size()];
        const long before = allocationsSoFar();
        const auto t0 = Clock::now();
        rt.renderer.render(c.data(), int(c.size()), pose, frame, {0, 0, 0}, g_light ? &kBenchLight : nullptr);
        const auto t1 = Clock::now();
        allocations += allocationsSoFar() - before;
        if (i >= 0)
            us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
    }
    Stats s = summarise(us);
    s.allocations = allocationsSoFar() < 0 ? -1.0 : double(allocations) / double(frames + frames / 10);
    return s;
}

struct Options {
    std::vector<std::string> float_models, aamq_models;
    int frames = 400, float_frames = 15;
};

void printHeader()
{
    std::printf("%-22s %7s %-7s %9s %9s %7s %7s | %9s %7s | %9s %7s %7s\n", "model", "size", "format", "median us",
                "p99 us", "fps", "allocs", "float us", "ratio", "opencv us", "ratio", "allocs");
}

// One row: the runtime's figures, then (when measured, > 0) the float renderer's and the OpenCV
// way's median time with the runtime's speed-up over each, and the OpenCV way's allocations.
void printRow(const std::string& name, int size, aamrt::PixelFormat format, const Stats& s, double float_us,
              const Stats* opencv = nullptr)
{
    char dims[16], allocs[16], fl[16], fl_ratio[16], cv_us[16], cv_ratio[16], cv_allocs[16];
    std::snprintf(dims, sizeof dims, "%dx%d", size, size);
    auto count = [](char* out, double v) {
        if (v < 0)
            std::snprintf(out, 16, "-");
        else
            std::snprintf(out, 16, v < 10 ? "%.1f" : "%.0f", v);
    };
    count(allocs, s.allocations);
    std::snprintf(fl, sizeof fl, float_us > 0 ? "%.0f" : "-", float_us);
    std::snprintf(fl_ratio, sizeof fl_ratio, float_us > 0 ? "%.1fx" : "-", float_us / s.median_us);
    std::snprintf(cv_us, sizeof cv_us, opencv ? "%.0f" : "-", opencv ? opencv->median_us : 0.0);
    std::snprintf(cv_ratio, sizeof cv_ratio, opencv ? "%.1fx" : "-", opencv ? opencv->median_us / s.median_us : 0.0);
    count(cv_allocs, opencv ? opencv->allocations : -1.0);
    std::printf("%-22s %7s %-7s %9.1f %9.1f %7.0f %7s | %9s %7s | %9s %7s %7s\n", name.c_str(), dims,
                aamrt::formatName(format), s.median_us, s.p99_us, s.fps, allocs, fl, fl_ratio, cv_us, cv_ratio, cv_allocs);
}

void describe(const std::string& name, const Runtime& rt, std::size_t float_bytes)
{
    std::printf("%s: %s, %d modes, %d samples, %s; .aamq %zu bytes", name.c_str(),
                rt.model.channels() == 1 ? "grey" : "colour", rt.model.modeCount(), rt.model.sampleCount(),
                rt.model.subdivided() ? "subdivided" : "dense", rt.byte_count);
    if (float_bytes)
        std::printf(" (float model %zu bytes, %.1f%%)", float_bytes, 100.0 * double(rt.byte_count) / double(float_bytes));
    std::printf("; arena %zu bytes\n", rt.arena_bytes);
}

const int kSizes[] = {128, 240, 480};
const aamrt::PixelFormat kFormats[] = {aamrt::PixelFormat::Rgb565, aamrt::PixelFormat::Rgb888};

int benchAamq(const Options& o)
{
    for (const std::string& path : o.aamq_models) {
        std::ifstream in(path, std::ios::binary);
        const std::vector<std::uint8_t> bytes{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
        Runtime rt;
        if (bytes.empty() || !openRuntime(bytes, rt, path)) {
            std::fprintf(stderr, "aam-bench: %s: cannot load\n", path.c_str());
            return 1;
        }
        describe(path, rt, 0);
        printHeader();
        for (int size : kSizes)
            for (aamrt::PixelFormat f : kFormats)
                printRow(path, size, f, timeRuntime(rt, size, f, o.frames), 0);
    }
    return 0;
}

#ifdef AAM_BENCH_FLOAT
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

int benchFloat(const Options& o)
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
#endif

bool parseCount(const char* s, int& out)
{
    char* end = nullptr;
    const long v = std::strtol(s, &end, 10);
    if (*end || v < 1 || v > 1000000)
        return false;
    out = int(v);
    return true;
}

}  // namespace

int main(int argc, char** argv)
{
    Options o;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        const char* v = i + 1 < argc ? argv[i + 1] : nullptr;
        if ((a == "--model" || a == "--aamq" || a == "--frames" || a == "--float-frames") && !v) {
            std::fprintf(stderr, "aam-bench: %s needs a value\n", a.c_str());
            return 2;
        }
        if (a == "--model")
            o.float_models.push_back(argv[++i]);
        else if (a == "--aamq")
            o.aamq_models.push_back(argv[++i]);
        else if (a == "--frames" && parseCount(argv[++i], o.frames)) {
        } else if (a == "--float-frames" && parseCount(argv[++i], o.float_frames)) {
        } else if (a == "--no-avx512") {
            g_simd = aamrt::Renderer::Simd::NoAvx512;
        } else if (a == "--no-avx2") {
            g_simd = aamrt::Renderer::Simd::NoAvx2;
        } else if (a == "--no-simd") {
            g_simd = aamrt::Renderer::Simd::None;
        } else if (a == "--light") {
            g_light = true;
        } else {
            std::fprintf(stderr,
                         "usage: aam-bench [--model FLOAT.aam]... [--aamq MODEL.aamq]... [--frames N] [--float-frames N] [--no-avx512 | --no-avx2 | --no-simd] [--light]\n");
            return a == "-h" || a == "--help" ? 0 : 2;
        }
    }
    aamrt::Renderer probe;
    probe.setSimd(g_simd);
    std::printf("aam-bench: one thread; times per frame include the whole render (c -> pixels); kernels: %s\n",
                probe.usesAvx512() ? "AVX-512 (colour RGB565 spans, texture) and AVX2"
                : probe.usesAvx2() ? "AVX2"
                : g_simd == aamrt::Renderer::Simd::None ? "portable"
                                                         : "SSE2 or NEON");
    if (!o.aamq_models.empty())
        if (int rc = benchAamq(o); rc != 0)
            return rc;
#ifdef AAM_BENCH_FLOAT
    try {
        if (!o.float_models.empty() || o.aamq_models.empty())
            return benchFloat(o);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "aam-bench: error: %s\n", e.what());
        return 1;
    }
#else
    if (o.aamq_models.empty()) {
        std::fprintf(stderr, "aam-bench: this build has no float renderer: give --aamq MODEL.aamq\n");
        return 2;
    }
#endif
    return 0;
}
