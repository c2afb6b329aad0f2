// Training, the model file, synthesis and projection on the bundled single-person set.
#include "error.h"
#include "file_io.h"
#include "projection.h"
#include "float_renderer.h"
#include "report.h"
#include "test_support.h"
#include "texture.h"

#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <opencv2/imgproc.hpp>

using namespace aam;
using aam::test::cootesModel;
using aam::test::cootesTest;
using aam::test::cootesTrain;
using aam::test::TempDir;

namespace {

Mat rawTextures(const AamModel& model, const std::vector<AnnotatedImage>& set)
{
    Mat raw(Eigen::Index(model.sampleCount()) * model.channels, Eigen::Index(set.size()));
    for (std::size_t i = 0; i < set.size(); ++i)
        raw.col(Eigen::Index(i)) =
            sampleTexture(loadImage(set[i].image_path, model.channels), set[i].points, model.frame);
    return raw;
}

double meanPsnr(const AamModel& model, const std::vector<AnnotatedImage>& set)
{
    double sum = 0;
    for (const auto& a : set)
        sum += project(model, loadImage(a.image_path, model.channels), a.points).psnr_db;
    return sum / double(set.size());
}

AamModel trainWithModes(int appearance_modes, bool all_modes = false)
{
    TrainOptions options;
    if (all_modes) {
        options.shape_modes.share = options.texture_modes.share = options.appearance_modes.share = 1.0;
    } else {
        options.appearance_modes.count = appearance_modes;
    }
    TrainReport report;
    return train(cootesTrain(), options, report);
}

}  // namespace

TEST_CASE("photometric normalisation is idempotent and iterates to a stable mean", "[texture]")
{
    const AamModel& model = cootesModel();
    Mat raw = rawTextures(model, cootesTrain());
    NormalisationResult r = normaliseTextures(raw, 1e-10);
    REQUIRE(r.converged);
    CHECK(r.iterations >= 2);
    CHECK(r.mean.mean() == Approx(0).margin(1e-12));
    CHECK(std::sqrt(r.mean.squaredNorm() / double(r.mean.size())) == Approx(1.0));
    for (Eigen::Index i = 0; i < r.textures.cols(); ++i) {
        Vec again;
        Photometric p = normaliseTexture(r.textures.col(i), r.mean, again);
        CHECK(p.alpha == Approx(1.0));
        CHECK(p.beta == Approx(0).margin(1e-12));
        CHECK((again - r.textures.col(i)).cwiseAbs().maxCoeff() < 1e-9);
    }
    // The same face under a uniform change of gain and offset normalises to the same texture.
    Vec brighter = 1.3 * raw.col(0).array() + 25.0;
    Vec a, b;
    normaliseTexture(raw.col(0), r.mean, a);
    normaliseTexture(brighter, r.mean, b);
    CHECK((a - b).cwiseAbs().maxCoeff() < 1e-9);
}

TEST_CASE("with every mode kept the training photos are rebuilt almost exactly", "[model]")
{
    AamModel model = trainWithModes(0, true);
    CHECK(model.appearanceModes() == int(cootesTrain().size()) - 1);
    for (const auto& a : cootesTrain()) {
        Projection p = project(model, loadImage(a.image_path, 1), a.points);
        // The model reproduces the photo's shape to a hundredth of a pixel; the texture up to the
        // resampling of the photo into the reference frame and back.
        CHECK(p.shape_rms_px < 0.01);
        CHECK(p.psnr_db > 36.0);
        // And c is exactly the one stored at training time for that photo.
        const auto& stored = *std::find_if(model.training_params.begin(), model.training_params.end(),
                                           [&](const auto& t) { return t.name == a.name; });
        CHECK((stored.c - p.c).norm() < 1e-6 * (1 + p.c.norm()));
    }
}

TEST_CASE("held-out error falls as appearance modes are added", "[model]")
{
    double previous = 0;
    for (int modes : {1, 3, 6, 12}) {
        double psnr = meanPsnr(trainWithModes(modes), cootesTest());
        INFO("modes " << modes << " held-out PSNR " << psnr);
        CHECK(psnr > previous);
        previous = psnr;
    }
    CHECK(previous > 29.0);
}

TEST_CASE("grey and colour models both train, render and project", "[model]")
{
    for (bool color : {false, true}) {
        const AamModel& model = cootesModel(color);
        CHECK(model.channels == (color ? 3 : 1));
        CHECK(model.texture.mean.size() == Eigen::Index(model.sampleCount()) * model.channels);
        cv::Mat face = renderFloat(model, Vec::Zero(model.appearanceModes()), defaultPose(model, 240, 240), 240, 240);
        CHECK(face.channels() == model.channels);
        // The mean face fills the frame less the margin and is a face, not flat.
        cv::Mat grey = face;
        if (color)
            cv::cvtColor(face, grey, cv::COLOR_RGB2GRAY);
        double covered = cv::countNonZero(grey) / double(240 * 240);
        CHECK(covered > 0.5);
        cv::Scalar mean, sd;
        cv::meanStdDev(grey, mean, sd, grey > 0);
        CHECK(sd[0] > 15);
        double psnr = meanPsnr(model, cootesTest());
        CHECK(psnr > 28.0);
        if (color) {
            // Skin is warmer than grey: red above blue over the face.
            cv::Scalar channels = cv::mean(face, grey > 0);
            CHECK(channels[0] > channels[2]);
        }
    }
}

TEST_CASE("subdivided sampling trains with V + E points per round", "[model]")
{
    TrainOptions options;
    options.sampling = Sampling::Subdivide;
    options.subdivisions = 2;
    options.mesh_path = aam::test::dataPath("cootes/triangles.txt");
    TrainReport report;
    AamModel model = train(cootesTrain(), options, report);
    // 58 points, 150 edges -> 208; then 208 + 579 = 787.
    CHECK(report.samples == 787);
    CHECK(model.frame.sample_triangles.size() == 93 * 16);
    CHECK(meanPsnr(model, cootesTest()) > 27.0);
}

TEST_CASE("the shape modes are head movements and explain most of the shape variance", "[model]")
{
    const AamModel& model = cootesModel();
    // The first shape mode moves the face as a whole (a head turn): most points move, and in the
    // same horizontal direction on both sides of the face, unlike a local expression change.
    Vec mode = model.shape.basis.col(0);
    int moving = 0;
    for (int k = 0; k < model.pointCount(); ++k)
        moving += std::hypot(mode[2 * k], mode[2 * k + 1]) > 0.3 / std::sqrt(double(model.pointCount()));
    CHECK(moving > model.pointCount() / 2);
    Vec share = cumulativeShare(model.shape.all_variances);
    CHECK(share[1] > 0.6);
}

TEST_CASE("model files round-trip and damaged ones are refused naming the file", "[model][errors]")
{
    TempDir dir;
    AamModel model = cootesModel(true);
    model.expressions.push_back({"smile", model.training_params[2].c});
    const std::string path = dir.path("m.aam");
    saveModel(path, model);
    AamModel back = loadModel(path);
    CHECK(back.channels == 3);
    CHECK(back.sampleCount() == model.sampleCount());
    CHECK((back.textureFromC() - model.textureFromC()).cwiseAbs().maxCoeff() == 0);
    REQUIRE(back.expressions.size() == 1);
    CHECK(back.expressions[0].name == "smile");
    CHECK(back.training_params.size() == model.training_params.size());

    auto bytes = readFileBytes(path);
    SECTION("truncated")
    {
        for (std::size_t keep : {std::size_t(0), std::size_t(5), std::size_t(20), bytes.size() / 2, bytes.size() - 1}) {
            writeFileAtomic(dir.path("t.aam"), bytes.data(), keep);
            CHECK_THROWS_WITH(loadModel(dir.path("t.aam")), Catch::Contains(dir.path("t.aam")));
        }
    }
    SECTION("a flipped bit fails the checksum")
    {
        bytes[bytes.size() / 3] ^= 0x10;
        writeFileAtomic(dir.path("f.aam"), bytes);
        CHECK_THROWS_WITH(loadModel(dir.path("f.aam")), Catch::Contains("checksum"));
    }
    SECTION("not a model")
    {
        CHECK_THROWS_WITH(loadModel(aam::test::dataPath("cootes/triangles.txt")), Catch::Contains("not an aam model"));
    }
}

TEST_CASE("rendering clamps parameters and treats NaN as the mean", "[render]")
{
    const AamModel& model = cootesModel();
    const Pose pose = defaultPose(model, 128, 128);
    Vec zero = Vec::Zero(model.appearanceModes());
    cv::Mat mean = renderFloat(model, zero, pose, 128, 128);
    Vec nan = zero;
    nan[0] = std::nan("");
    nan[1] = INFINITY;
    CHECK(cv::norm(renderFloat(model, nan, pose, 128, 128), mean, cv::NORM_INF) == 0);
    Vec far = zero, limit = zero;
    far[0] = 100 * model.appearanceSd()[0];
    limit[0] = 3 * model.appearanceSd()[0];
    CHECK(cv::norm(renderFloat(model, far, pose, 128, 128), renderFloat(model, limit, pose, 128, 128),
                   cv::NORM_INF) == 0);
    CHECK(cv::norm(renderFloat(model, limit, pose, 128, 128), mean, cv::NORM_INF) > 20);
    CHECK_THROWS_WITH(renderFloat(model, Vec::Zero(2), pose, 128, 128), Catch::Contains("appearance parameters"));
}

TEST_CASE("the bad inputs of a training set each give their error", "[dataset][errors]")
{
    TempDir dir;
    for (int i = 0; i < 3; ++i)
        aam::test::copyAnnotated(cootesTrain()[std::size_t(i)], dir.path());
    const std::string stem = cootesTrain()[1].name;
    SECTION("differing point counts")
    {
        dir.write(stem + ".pts", "version: 1\nn_points: 3\n{\n10 10\n20 20\n30 10\n}\n");
        CHECK_THROWS_WITH(readDataset({dir.path()}, true), Catch::Contains(stem + ".pts") && Catch::Contains("58"));
    }
    SECTION("a landmark file without its image")
    {
        std::filesystem::remove(dir.path(stem + ".png"));
        CHECK_THROWS_WITH(readDataset({dir.path()}, true), Catch::Contains(stem + ".pts") && Catch::Contains("no image"));
    }
    SECTION("points outside the image")
    {
        Shape s = cootesTrain()[1].points;
        s[10] = 900;
        writePts(dir.path(stem + ".pts"), s);
        CHECK_THROWS_WITH(readDataset({dir.path()}, true), Catch::Contains(stem + ".pts") && Catch::Contains("outside"));
    }
    SECTION("an image that does not decode")
    {
        dir.write(stem + ".png", "not a png");
        CHECK_THROWS_WITH(readDataset({dir.path()}, true), Catch::Contains(stem + ".png") && Catch::Contains("decode"));
    }
    SECTION("no annotated photos at all")
    {
        TempDir empty;
        CHECK_THROWS_WITH(readDataset({empty.path()}, true), Catch::Contains("no annotated images"));
    }
    SECTION("a good set reads")
    {
        CHECK(readDataset({dir.path()}, true).size() == 3);
    }
}
