// aam-bench's parts (aam_bench.cpp is its command line): the runtime's timing on .aamq models
// (render_bench.cpp, also on the board) and, on the desktop, the float renderer's and the plain
// OpenCV way's on the same c (render_bench_float.cpp).
#pragma once

#include "aamq_file.h"
#include "aamrt/renderer.h"

#include <cstdint>
#include <string>
#include <vector>

namespace aam::bench {

struct BenchOptions {
    std::vector<std::string> float_models, aamq_models;
    int frames = 400, float_frames = 15;
};

// --no-avx512, --no-avx2, --no-simd: the kernels every renderer of the run uses.
extern aamrt::Renderer::Simd g_simd;
// --light: every frame drawn in another light (an avatar stream's, docs/avatar-stream.md "Light").
extern bool g_light;
// --head: for a model with HEAD_3D, the same frames again with the head turned (yaw -30..30,
// pitch -10..10 degrees), and the ratio to the 2D render of the same run.
extern bool g_head;

struct Stats {
    double median_us = 0, p99_us = 0, fps = 0;
    double allocations = -1;  // heap allocations per frame; -1: not counted (sanitizer build)
};

using Runtime = aamrt::host::HostedModel;

long allocationsSoFar();
Stats summarise(std::vector<double>& us);
// Parameter vectors the frames cycle through: every mode from -3 to +3 sd.
std::vector<std::vector<float>> sweep(int modes, const float* sd);
bool openRuntime(const std::vector<std::uint8_t>& bytes, Runtime& rt, const std::string& name);
Stats timeRuntime(Runtime& rt, int size, aamrt::PixelFormat format, int frames, bool turned = false);
void printHeader();
void printRow(const std::string& name, int size, aamrt::PixelFormat format, const Stats& s, double float_us,
              const Stats* opencv = nullptr);
void describe(const std::string& name, const Runtime& rt, std::size_t float_bytes);

extern const int kSizes[3];
extern const aamrt::PixelFormat kFormats[2];

// The .aamq models of --aamq; the float models of --model, or the bundled photos' (desktop).
int benchAamq(const BenchOptions& o);
int benchFloat(const BenchOptions& o);

}  // namespace aam::bench
