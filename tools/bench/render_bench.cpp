#include "render_bench.h"

#include "aamrt/model.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>

#ifdef AAM_BENCH_COUNT_ALLOCATIONS
#include "alloc_counter.h"
#endif

namespace aam::bench {

using Clock = std::chrono::steady_clock;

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

aamrt::Renderer::Simd g_simd = aamrt::Renderer::Simd::Widest;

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

bool g_head = false;

// The head's pose of frame i of a turned run: a slow sweep of yaw and pitch (radians).
aamrt::HeadPose benchHead(int i)
{
    constexpr float kRadians = 3.14159265f / 180.0f;
    const float phase = float(i % 60) / 60.0f;  // 0..1
    return {(-30.0f + 60.0f * phase) * kRadians, (10.0f - 20.0f * float(i % 7) / 6.0f) * kRadians, 0.0f};
}

Stats timeRuntime(Runtime& rt, int size, aamrt::PixelFormat format, int frames, bool turned)
{
    std::vector<float> sd(std::size_t(rt.model.modeCount()));
    for (int j = 0; j < rt.model.modeCount(); ++j)
        sd[std::size_t(j)] = rt.model.modeSd(j);
    const auto params = sweep(rt.model.modeCount(), sd.data());
    const int stride = size * aamrt::bytesPerPixel(format);
    const aamrt::host::AlignedBuffer pixels = aamrt::host::allocateAligned(std::size_t(stride) * size);
    const aamrt::Frame frame{pixels.get(), size, size, stride, format};
    const aamrt::Pose pose = aamrt::defaultPose(rt.model, size, size);
    std::vector<double> us;
    us.reserve(std::size_t(frames));
    long allocations = 0;
    for (int i = -frames / 10; i < frames; ++i) {  // the first tenth warms caches, not counted
        const auto& c = params[std::size_t(i + frames) % params.size()];
        const aamrt::HeadPose head = benchHead(i + frames);
        const long before = allocationsSoFar();
        const auto t0 = Clock::now();
        rt.renderer.render(c.data(), int(c.size()), pose, frame, {0, 0, 0}, g_light ? &kBenchLight : nullptr,
                           turned ? &head : nullptr);
        const auto t1 = Clock::now();
        allocations += allocationsSoFar() - before;
        if (i >= 0)
            us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
    }
    Stats s = summarise(us);
    s.allocations = allocationsSoFar() < 0 ? -1.0 : double(allocations) / double(frames + frames / 10);
    return s;
}

void printHeader()
{
    std::printf("%-22s %7s %-7s %9s %9s %7s %7s | %9s %7s | %9s %7s %7s\n", "model", "size", "format", "median us",
                "p99 us", "fps", "allocs", "float us", "ratio", "opencv us", "ratio", "allocs");
}

// One row: the runtime's figures, then (when measured, > 0) the float renderer's and the OpenCV
// way's median time with the runtime's speed-up over each, and the OpenCV way's allocations.
void printRow(const std::string& name, int size, aamrt::PixelFormat format, const Stats& s, double float_us,
              const Stats* opencv)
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

const int kSizes[3] = {128, 240, 480};
const aamrt::PixelFormat kFormats[2] = {aamrt::PixelFormat::Rgb565, aamrt::PixelFormat::Rgb888};

int benchAamq(const BenchOptions& o)
{
    for (const std::string& path : o.aamq_models) {
        // Read and checked as every device program reads a model (runtime/host/aamq_file.h).
        Runtime rt;
        rt.renderer.setSimd(g_simd);
        if (!aamrt::host::loadAamqFile("aam-bench", path.c_str(), aamrt::host::HostedUse::Render, rt))
            return 1;
        describe(path, rt, 0);
        printHeader();
        const bool turned = g_head && rt.model.hasHead3d();
        if (g_head && !turned)
            std::printf("(%s has no HEAD_3D: --head times nothing more)\n", path.c_str());
        for (int size : kSizes)
            for (aamrt::PixelFormat f : kFormats) {
                const Stats flat = timeRuntime(rt, size, f, o.frames);
                printRow(path, size, f, flat, 0);
                if (!turned)
                    continue;
                const Stats head = timeRuntime(rt, size, f, o.frames, true);
                printRow(path + " turned", size, f, head, 0);
                std::printf("%-22s %7s %-7s %8.2fx the 2D render's median time (same run)\n", "  head turned", "",
                            aamrt::formatName(f), head.median_us / flat.median_us);
            }
    }
    return 0;
}

}  // namespace aam::bench
