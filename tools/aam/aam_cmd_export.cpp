// aam export MODEL -o MODEL.aamq [--texture-bits 8|16] [--shape-bits 8|16] [--mean-bits 8|16] [--no-3d]
// Quantizes a float model for the device runtime and reports what it costs: file size against
// the float model, and PSNR of runtime renders against the float renderer over the +-3 sd sweep
// and the training set's c. A model with a 3D shape carries its depths (HEAD_3D), so that the
// board can turn the head.
#include "commands.h"

#include "aam_model.h"
#include "error.h"
#include "exporter.h"
#include "expression_apart.h"
#include "output_file.h"

#include <cstdio>
#include <filesystem>
#include <iostream>

namespace {

aam::cli::CommandSetup exportSetup = [](CLI::App& app) {
    struct Args {
        std::string model, output, size = "240x240";
        aam::ExportOptions options;
        bool no_report = false, verbose = false, no_3d = false, no_expression_apart = false;
    };
    auto args = std::make_shared<Args>();
    app.add_option("model", args->model, "float model file (aam train)")->required();
    app.add_option("-o,--output", args->output, ".aamq file to write (a file atomically; a device or FIFO straight through)")->required();
    app.add_option("--texture-bits", args->options.texture_bits, "texture basis codes: 8 or 16")
        ->check(CLI::IsMember({8, 16}))
        ->capture_default_str();
    app.add_option("--shape-bits", args->options.shape_bits, "shape basis codes: 8, 16 or 32")
        ->check(CLI::IsMember({8, 16, 32}))
        ->capture_default_str();
    app.add_option("--mean-bits", args->options.mean_bits, "texture mean: 8 or 16 bits")
        ->check(CLI::IsMember({8, 16}))
        ->capture_default_str();
    app.add_option("--size", args->size, "frame size WxH for the quantization report")->capture_default_str();
    app.add_flag("--no-report", args->no_report, "skip the quantization-error report");
    app.add_flag("--no-3d", args->no_3d, "leave the 3D shape's depths (HEAD_3D) out, and C_BY_ANGLES with them: for "
                 "runtimes before HEAD_3D, which refuse a file with it");
    app.add_flag("--no-expression-apart", args->no_expression_apart,
                 "leave c's change with the head's angles (C_BY_ANGLES) out: for runtimes before it, which refuse a "
                 "file with it (HEAD_3D stays)");
    app.add_flag("-v,--verbose", args->verbose, "print the PSNR of every rendered case");
    return [args] {
        int width = 0, height = 0, used = 0;
        if (std::sscanf(args->size.c_str(), "%dx%d%n", &width, &height, &used) != 2 || used != int(args->size.size()) ||
            width < 1 || height < 1 || width > 4096 || height > 4096)
            aam::fail("--size must be WxH (e.g. 240x240), got '" + args->size + "'");
        const aam::AamModel model = aam::loadModel(args->model);
        args->options.head3d = !args->no_3d;
        args->options.c_by_angles = !args->no_expression_apart;
        aam::ExportSummary summary;
        const std::vector<std::uint8_t> bytes = aam::exportAamq(model, args->options, &summary);
        // A regular file or a symlink's target is replaced atomically; -o /dev/stdout or a FIFO
        // is written through (never replaced by a regular file).
        char error[8600];
        if (!aam::output::writeFile(args->output.c_str(), bytes.data(), bytes.size(), error, sizeof error))
            aam::fail(error);
        const auto float_bytes = std::filesystem::file_size(args->model);
        std::printf("wrote %s: %zu bytes (float model %ju bytes, %.1f%%; %s, %d modes, %d samples, %d channel%s)\n",
                    args->output.c_str(), bytes.size(), std::uintmax_t(float_bytes),
                    100.0 * double(bytes.size()) / double(float_bytes),
                    model.frame.sampling == aam::Sampling::Dense ? "dense" : "subdivided", model.appearanceModes(),
                    model.sampleCount(), model.channels, model.channels == 1 ? "" : "s");
        std::printf("quantization: shape basis %d bits, texture basis %d bits, texture mean %d bits\n",
                    args->options.shape_bits, args->options.texture_bits, args->options.mean_bits);
        if (model.shape3d.empty())
            std::printf("head pose: none (a 2D model; aam train --3d gives one the board can turn)\n");
        else if (args->no_3d)
            std::printf("head pose: left out (--no-3d); the board draws the face in 2D\n");
        else
            std::printf("head pose: HEAD_3D, the face's depths (%d points x %d modes); they account for %.1f%% of "
                        "the modes' 2D shape change\n",
                        model.pointCount(), model.appearanceModes(), 100.0 * summary.head3d_explained);
        if (!model.shape3d.empty() && !args->no_3d)
            std::printf("the expression apart from the pose: %s\n",
                        !aam::pose3d::hasCByAngles(model) ? "not learnt (trained before it was), not in the file"
                        : args->no_expression_apart       ? "left out (--no-expression-apart)"
                                                          : "C_BY_ANGLES, c's change with the head's angles");
        if (args->no_report)
            return 0;
        const aam::QuantizationReport r = aam::measureQuantization(model, bytes, width, height);
        if (args->verbose)
            for (const auto& c : r.cases)
                std::printf("  %-28s %6.2f dB  max error %3.0f\n", c.name.c_str(), c.psnr_db, c.max_abs_error);
        std::printf("PSNR of quantized vs float renders at %dx%d over the face, %zu cases (+-3 sd sweep and "
                    "%zu training c): min %.2f dB (%s), mean %.2f dB\n",
                    width, height, r.cases.size(), model.training_params.size(), r.min_psnr_db, r.worst.c_str(),
                    r.mean_psnr_db);
        return 0;
    };
};

AAM_COMMAND(60, "export", "quantize a model for the device runtime (.aamq) and report the error", exportSetup);

}  // namespace
