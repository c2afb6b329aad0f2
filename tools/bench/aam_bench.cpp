// aam-bench: per-frame time of the fixed-point runtime (median, p99, frames per second) and its
// heap allocations per frame at 128x128, 240x240 and 480x480 in RGB565 and RGB888, for grey and
// colour models, with arena and model sizes; on the desktop also, in the same process and on the
// same c, the float reference renderer (renderFloat) and the plain OpenCV way (cv::PCA and one
// cv::warpAffine per triangle, opencv_baseline.h), each with its ratio. The parts: render_bench.h.
//
//   aam-bench                          train grey and colour models from the bundled photos (desktop)
//   aam-bench --model a.aam ...        float models (exported in-process; desktop)
//   aam-bench --aamq a.aamq ...        quantized models only, no float ratio (also on the board)
//   --frames N (runtime frames per case, default 400), --float-frames N (default 15)
//   --no-avx512 (x86-64: stop at AVX2), --no-avx2 (the SSE2 kernels even on a CPU with AVX2),
//   --no-simd (the portable code), --light (another light), --head (HEAD_3D models: the head turned too)
#include "render_bench.h"

#include <CLI/CLI.hpp>

#include <cstdio>
#include <exception>

int main(int argc, char** argv)
{
    using namespace aam::bench;
    CLI::App app{"aam-bench: the runtime's time and allocations per frame (and the float renderer's and OpenCV's)"};
    BenchOptions o;
    bool no_avx512 = false, no_avx2 = false, no_simd = false;
    app.add_option("--model", o.float_models, "a float model (exported in-process; desktop)");
    app.add_option("--aamq", o.aamq_models, "a quantized model (no float ratio; also on the board)");
    app.add_option("--frames", o.frames, "runtime frames per case")->capture_default_str()->check(CLI::Range(1, 1000000));
    app.add_option("--float-frames", o.float_frames, "float and OpenCV frames per case")
        ->capture_default_str()
        ->check(CLI::Range(1, 1000000));
    auto* avx512 = app.add_flag("--no-avx512", no_avx512, "x86-64: stop at AVX2");
    auto* avx2 = app.add_flag("--no-avx2", no_avx2, "the SSE2 kernels even on a CPU with AVX2");
    auto* simd = app.add_flag("--no-simd", no_simd, "the portable code");
    avx512->excludes(avx2)->excludes(simd);
    avx2->excludes(simd);
    app.add_flag("--light", g_light, "every frame drawn in another light (an avatar stream's)");
    app.add_flag("--head", g_head, "a model with HEAD_3D: the same frames with the head turned too, and the ratio");
    CLI11_PARSE(app, argc, argv);
    g_simd = no_simd     ? aamrt::Renderer::Simd::None
             : no_avx2   ? aamrt::Renderer::Simd::NoAvx2
             : no_avx512 ? aamrt::Renderer::Simd::NoAvx512
                         : aamrt::Renderer::Simd::Widest;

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
