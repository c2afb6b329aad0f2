// aam-train-bench: how long training takes at scale. Builds N training photos from the bundled
// single-person set (each a real photo under a small random similarity transform and a change of
// brightness and contrast, landmarks moved with it) and trains a dense model whose reference
// frame has about P pixels, printing the time of every stage. A benchmark, not a test.
#include "dataset.h"
#include "procrustes.h"
#include "trainer.h"

#include <CLI/CLI.hpp>
#include <chrono>
#include <ctime>
#include <cstdio>
#include <map>
#include <opencv2/imgproc.hpp>
#include <random>

int main(int argc, char** argv)
{
    CLI::App app{"aam-train-bench: time training on many photos derived from the bundled set"};
    int count = 1000;
    double pixels = 40000;
    bool color = false;
    std::string data = AAM_DATA_DIR "/cootes/train";
    app.add_option("-n,--images", count, "training photos")->capture_default_str();
    app.add_option("-p,--pixels", pixels, "approximate reference-frame pixels (texture length per channel)")
        ->capture_default_str();
    app.add_flag("--color", color, "colour model");
    app.add_option("--data", data, "folder of annotated photos to derive from")->capture_default_str();
    CLI11_PARSE(app, argc, argv);

    auto base = aam::readDataset({data}, true);
    std::map<std::string, cv::Mat> pixels_of;
    for (const auto& a : base)
        pixels_of[a.image_path] = aam::loadImage(a.image_path, color ? 3 : 1);

    // Derived photos: warp parameters per photo; pixels are produced on demand by the source.
    std::mt19937 rng(1234);
    std::uniform_real_distribution<double> angle(-0.08, 0.08), scale(0.93, 1.07), shift(-12, 12), gain(0.85, 1.15),
        offset(-15, 15);
    struct Variant {
        cv::Mat affine;
        double gain, offset;
    };
    std::vector<aam::AnnotatedImage> images;
    std::map<std::string, Variant> variants;
    for (int i = 0; i < count; ++i) {
        aam::AnnotatedImage a = base[std::size_t(i) % base.size()];
        double s = scale(rng), t = angle(rng);
        aam::Similarity sim{s * std::cos(t), s * std::sin(t), 0, 0};
        // Rotate and scale about the image centre, then shift.
        double cx = a.width / 2.0, cy = a.height / 2.0, dx = shift(rng), dy = shift(rng);
        sim.tx = cx - (sim.a * cx - sim.b * cy) + dx;
        sim.ty = cy - (sim.b * cx + sim.a * cy) + dy;
        cv::Mat affine = (cv::Mat_<double>(2, 3) << sim.a, -sim.b, sim.tx, sim.b, sim.a, sim.ty);
        a.points = aam::applySimilarity(sim, a.points);
        for (int k = 0; k < aam::pointCount(a.points); ++k) {
            a.points[2 * k] = std::clamp(a.points[2 * k], 0.0, double(a.width - 1));
            a.points[2 * k + 1] = std::clamp(a.points[2 * k + 1], 0.0, double(a.height - 1));
        }
        a.name += "-" + std::to_string(i);
        a.image_path += "#" + std::to_string(i);
        variants[a.image_path] = {affine, gain(rng), offset(rng)};
        images.push_back(a);
    }
    aam::ImageSource source = [&](const aam::AnnotatedImage& a, int) {
        const Variant& v = variants.at(a.image_path);
        const cv::Mat& original = pixels_of.at(a.image_path.substr(0, a.image_path.rfind('#')));
        cv::Mat out;
        cv::warpAffine(original, out, v.affine, original.size(), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
        out.convertTo(out, -1, v.gain, v.offset);
        return out;
    };

    // Pick the face width that gives about `pixels` reference pixels: area grows with its square.
    aam::TrainOptions options;
    options.color = color;
    {
        aam::TrainReport probe;
        options.face_width = 100;
        std::vector<aam::AnnotatedImage> few(images.begin(), images.begin() + std::min<int>(count, 4));
        aam::train(few, options, probe, {}, source);
        options.face_width = 100 * std::sqrt(pixels / probe.samples);
    }
    std::printf("training %d photos (%s), face width %.0f px\n", count, color ? "colour" : "grey", options.face_width);
    aam::TrainReport report;
    auto start = std::chrono::steady_clock::now();
    std::clock_t cpu_start = std::clock();
    aam::AamModel model = aam::train(images, options, report, {}, source);
    double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    double cpu = double(std::clock() - cpu_start) / CLOCKS_PER_SEC;
    std::printf("%d sample points x %d channel(s) = %d texture values per photo\n", report.samples, model.channels,
                report.samples * model.channels);
    for (const auto& t : report.timings)
        std::printf("  %-32s %8.2f s\n", t.stage.c_str(), t.seconds);
    std::printf("  %-32s %8.2f s wall, %.2f s CPU (all threads; a busy machine inflates wall time)\n", "total",
                total, cpu);
    std::printf("modes kept: shape %d, texture %d, appearance %d\n", model.shape.modes(), model.texture.modes(),
                model.appearanceModes());
    return 0;
}
