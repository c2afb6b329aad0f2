// Fitting (model/fit/) on the bundled man's held-out photos, on other people and on background.
#include "test_support.h"

#include "detect.h"
#include "evaluation.h"
#include "fitter.h"
#include "float_renderer.h"

#include <Eigen/Core>
#include <catch2/catch.hpp>
#include <opencv2/imgproc.hpp>
#include <limits>
#include <map>
#include <set>

using namespace aam;

namespace {

// The model fitting is measured with (docs/fitting.md): more shape and texture modes than the
// rendering default, since a fit can only land on shapes the modes make.
const AamModel& fittingModel(bool color)
{
    static std::map<bool, AamModel> cache;
    auto it = cache.find(color);
    if (it == cache.end()) {
        Eigen::setNbThreads(1);
        TrainOptions options;
        options.color = color;
        options.shape_modes.share = 0.995;
        options.texture_modes.share = 0.99;
        TrainReport report;
        it = cache.emplace(color, train(test::cootesTrain(), options, report)).first;
    }
    return it->second;
}

const fit::FitModel& fitModel(bool color)
{
    static std::map<bool, fit::FitModel> cache;
    auto it = cache.find(color);
    if (it == cache.end())
        it = cache.emplace(color, fit::buildFitModel(fittingModel(color))).first;
    return it->second;
}

double cosine(const Eigen::VectorXd& a, const Eigen::VectorXd& b)
{
    return a.dot(b) / (a.norm() * b.norm());
}

}  // namespace

TEST_CASE("a held-out photo fitted from a perturbed box lands within a few pixels of its marks", "[fit]")
{
    const bool color = GENERATE(false, true);
    const AamModel& model = fittingModel(color);
    const fit::FitModel& fm = fitModel(color);
    std::mt19937 rng(42);
    double sum = 0;
    int fits = 0;
    for (const AnnotatedImage& a : test::cootesTest()) {
        const cv::Mat photo = loadImage(a.image_path, model.channels);
        const fit::ImagePyramid pyramid = fit::buildPyramid(fm, photo);
        for (int trial = 0; trial < 3; ++trial) {
            const Shape start = fit::perturbedStart(model.frame.mean_shape, a.points, {0.05, 0.05, 5}, rng);
            const fit::FitResult r = fit::fitFrom(fm, pyramid, start, {});
            const double before = fit::meanPointError(start, a.points), after = fit::meanPointError(r.points, a.points);
            INFO(a.name << " trial " << trial << ": start " << before << " px, fit " << after << " px, residual "
                        << r.residual);
            CHECK(after < 6.0);
            CHECK(after < 0.6 * before);
            CHECK(r.converged);
            CHECK(r.settled);
            CHECK(r.iterations > 0);
            CHECK(r.times.total > 0);
            sum += after;
            ++fits;
        }
    }
    // The model's shapes reach these photos' marks within 2.8 px on average (docs/fitting.md).
    CHECK(sum / fits < 4.5);
}

TEST_CASE("a start 10% of the face off (and 10 degrees) still converges", "[fit]")
{
    const AamModel& model = fittingModel(false);
    const fit::FitModel& fm = fitModel(false);
    std::mt19937 rng(7);
    for (const AnnotatedImage& a : test::cootesTest()) {
        const fit::ImagePyramid pyramid = fit::buildPyramid(fm, loadImage(a.image_path, 1));
        const Shape start = fit::perturbedStart(model.frame.mean_shape, a.points, {0.10, 0.10, 10}, rng);
        const fit::FitResult r = fit::fitFrom(fm, pyramid, start, {});
        INFO(a.name << ": fit " << fit::meanPointError(r.points, a.points) << " px");
        CHECK(fit::meanPointError(r.points, a.points) < 6.0);
        CHECK(r.converged);
    }
}

TEST_CASE("automatic initialisation finds and fits every held-out photo of the man", "[fit]")
{
    const bool color = GENERATE(false, true);
    const AamModel& model = fittingModel(color);
    const fit::FitModel& fm = fitModel(color);
    for (const AnnotatedImage& a : test::cootesTest()) {
        const fit::ImagePyramid pyramid = fit::buildPyramid(fm, loadImage(a.image_path, model.channels));
        const fit::FitResult r = fit::fitAutomatic(fm, pyramid);
        INFO(a.name << ": fit " << fit::meanPointError(r.points, a.points) << " px, residual " << r.residual);
        CHECK(fit::meanPointError(r.points, a.points) < 6.0);
        CHECK(r.converged);
    }
}

TEST_CASE("someone else, or no face at all, is reported lost", "[fit]")
{
    const fit::FitModel& fm = fitModel(false);
    std::vector<std::pair<std::string, cv::Mat>> photos;
    for (const char* name : {"imm/09-1m.jpg", "imm/13-1m.jpg", "franck/franck_01829.jpg"})
        photos.emplace_back(name, loadImage(test::dataPath(name), 1));
    // The background beside the man's head in a held-out photo (his face starts at x = 295).
    const cv::Mat held_out = loadImage(test::cootesTest()[0].image_path, 1);
    photos.emplace_back("background crop", held_out(cv::Rect(0, 0, 280, 480)).clone());
    for (const auto& [name, photo] : photos) {
        const fit::FitResult r = fit::fitAutomatic(fm, fit::buildPyramid(fm, photo));
        INFO(name << ": residual " << r.residual);
        CHECK_FALSE(r.converged);
        CHECK_FALSE(r.reason.empty());
    }
}

TEST_CASE("the two solvers agree on easy starts", "[fit]")
{
    const AamModel& model = fittingModel(false);
    const fit::FitModel& fm = fitModel(false);
    std::mt19937 rng(3);
    fit::FitOptions simultaneous;
    simultaneous.solver = fit::Solver::Simultaneous;
    for (const AnnotatedImage& a : test::cootesTest()) {
        const fit::ImagePyramid pyramid = fit::buildPyramid(fm, loadImage(a.image_path, 1));
        const Shape start = fit::perturbedStart(model.frame.mean_shape, a.points, {0.02, 0.02, 2}, rng);
        const fit::FitResult po = fit::fitFrom(fm, pyramid, start, {});
        const fit::FitResult si = fit::fitFrom(fm, pyramid, start, simultaneous);
        INFO(a.name << ": project-out " << fit::meanPointError(po.points, a.points) << " px, simultaneous "
                    << fit::meanPointError(si.points, a.points) << " px from the marks");
        CHECK(fit::meanPointError(po.points, si.points) < 1.5);
        CHECK(po.converged);
        CHECK(si.converged);
    }
}

TEST_CASE("the project-out Jacobian matches finite differences of a warped face", "[fit]")
{
    // A photo made of the model's own mean face, placed by a known similarity: there the warped
    // photo is the template, and moving the warp by a parameter changes it by that parameter's
    // steepest-descent image. Rendered 4x larger and halved twice, so that the photo is smooth
    // (8-bit steps would swamp differences of a tenth of a pixel).
    const AamModel& model = fittingModel(false);
    const fit::FitModel& fm = fitModel(false);
    Pose pose;
    pose.scale = 1.6 * 4;
    pose.rotation = 0.1;
    pose.tx = 320 * 4;
    pose.ty = 240 * 4;
    const cv::Mat large =
        renderShapeTexture(model, model.frame.mean_shape, model.texture.mean, pose, 640 * 4, 480 * 4, cv::Scalar(90));
    fit::ImagePyramid pyramid;
    cv::Mat level_image;
    large.convertTo(level_image, CV_32F);
    for (int halving = 0; halving < 6; ++halving) {
        cv::Mat next;
        cv::pyrDown(level_image, next);
        level_image = next;
        if (halving >= 1)
            pyramid.levels.push_back(level_image);
    }
    const Shape placed = placeShape(model, model.frame.mean_shape, pose) / 4.0;
    for (std::size_t l = 0; l < fm.levels.size(); ++l) {
        const fit::FitLevel& level = fm.levels[l];
        const Similarity to_photo = alignSimilarity(level.mesh, placed, Eigen::VectorXd::Ones(fm.pointCount()));
        // Compared inside the mesh only: at its edge the photo has background where the
        // template's gradients extend the face.
        std::set<std::pair<int, int>> covered;
        for (const fit::LevelPixel& p : level.pixels)
            covered.emplace(p.x, p.y);
        std::vector<Eigen::Index> interior;
        for (std::size_t i = 0; i < level.pixels.size(); ++i) {
            const int x = level.pixels[i].x, y = level.pixels[i].y;
            bool inner = true;
            for (int d = -2; d <= 2 && inner; ++d)
                inner = covered.count({x + d, y - 2}) && covered.count({x + d, y + 2}) && covered.count({x - 2, y + d}) &&
                        covered.count({x + 2, y + d});
            if (inner)
                interior.push_back(Eigen::Index(i));
        }
        REQUIRE(interior.size() > level.pixels.size() / 3);
        for (int j = 0; j < level.parameters(); ++j) {
            const double step = 2.0;  // level pixels along a unit basis vector (a point moves < 0.5 px)
            const Shape plus = applySimilarity(to_photo, level.mesh + step * level.shape_basis.col(j));
            const Shape minus = applySimilarity(to_photo, level.mesh - step * level.shape_basis.col(j));
            const fit::VecF difference =
                (fit::warpToReference(fm, l, pyramid, plus) - fit::warpToReference(fm, l, pyramid, minus)) / float(2 * step);
            const fit::VecF analytic = level.mean_gradient_x.col(0).cwiseProduct(level.jacobian_x.col(j)) +
                                       level.mean_gradient_y.col(0).cwiseProduct(level.jacobian_y.col(j));
            Eigen::VectorXd a(interior.size()), b(interior.size());
            for (std::size_t i = 0; i < interior.size(); ++i) {
                a[Eigen::Index(i)] = difference[interior[i]];
                b[Eigen::Index(i)] = analytic[interior[i]];
            }
            INFO("level " << l << " parameter " << j);
            CHECK(cosine(a, b) > 0.93);
            // The project-out images are the same with the appearance and normalisation taken out.
            const fit::VecF along = level.projected.transpose() * level.project_out_sd_t.row(j).transpose();
            CHECK(along.norm() < 1e-3 * level.project_out_sd_t.row(j).norm());
        }
    }
}

TEST_CASE("fitting refuses what it cannot fit, naming the problem", "[fit]")
{
    const AamModel& model = fittingModel(false);
    const fit::FitModel& fm = fitModel(false);
    SECTION("a model without shape or texture modes")
    {
        AamModel no_shape = model;
        no_shape.shape.basis.resize(no_shape.shape.basis.rows(), 0);
        no_shape.shape.variances.resize(0);
        CHECK_THROWS_WITH(fit::buildFitModel(no_shape), Catch::Contains("no shape modes"));
        AamModel no_texture = model;
        no_texture.texture.basis.resize(no_texture.texture.basis.rows(), 0);
        CHECK_THROWS_WITH(fit::buildFitModel(no_texture), Catch::Contains("no texture modes"));
    }
    SECTION("an image of another channel count, an empty image")
    {
        const cv::Mat colour = loadImage(test::cootesTest()[0].image_path, 3);
        CHECK_THROWS_WITH(fit::buildPyramid(fm, colour, "x.png"), Catch::Contains("x.png") && Catch::Contains("3 channels"));
        CHECK_THROWS_WITH(fit::buildPyramid(fm, cv::Mat(), "y.png"), Catch::Contains("y.png") && Catch::Contains("empty"));
    }
    SECTION("a start with the wrong point count or a coordinate that is not a number")
    {
        const fit::ImagePyramid pyramid = fit::buildPyramid(fm, loadImage(test::cootesTest()[0].image_path, 1));
        Shape start = test::cootesTest()[0].points;
        CHECK_THROWS_WITH(fit::fitFrom(fm, pyramid, start.head(20)), Catch::Contains("10 points"));
        start[7] = std::nan("");
        CHECK_THROWS_WITH(fit::fitFrom(fm, pyramid, start), Catch::Contains("not a number"));
        start[7] = std::numeric_limits<double>::infinity();
        CHECK_THROWS_WITH(fit::fitFrom(fm, pyramid, start), Catch::Contains("not a number"));
    }
}

TEST_CASE("a start far outside the photo is lost at once whatever its size", "[fit]")
{
    // One point at 1e40 (beyond float range) used to crash the warp: its float map turned NaN,
    // and NaN passed std::clamp into an int conversion.
    const fit::FitModel& fm = fitModel(false);
    const AnnotatedImage& a = test::cootesTest()[0];
    const fit::ImagePyramid pyramid = fit::buildPyramid(fm, loadImage(a.image_path, 1));
    for (const double far : {1e40, -1e40, 1e30, 1e6, std::numeric_limits<double>::max()}) {
        INFO("one point at " << far);
        Shape start = a.points;
        start[0] = start[1] = far;
        const fit::FitResult r = fit::fitFrom(fm, pyramid, start);
        CHECK_FALSE(r.converged);
        CHECK(r.reason == "the start lies far outside the photo");
        Shape all_far = Shape::Constant(a.points.size(), far);
        CHECK(fit::fitFrom(fm, pyramid, all_far).reason == "the start lies far outside the photo");
    }
    // Within the photo and its own size around it a start is fitted (this one from the marks).
    CHECK(fit::withinStartReach(a.points, pyramid.width(), pyramid.height()));
    Shape shifted = a.points;
    for (int k = 0; k < pointCount(shifted); ++k)
        shifted[2 * k] += pyramid.width();  // the face moved one photo width right: still in reach
    CHECK(fit::withinStartReach(shifted, pyramid.width(), pyramid.height()));
    CHECK(fit::fitFrom(fm, pyramid, shifted).reason != "the start lies far outside the photo");
}

TEST_CASE("the evaluation protocol's pieces", "[fit]")
{
    const Shape truth = test::cootesTest()[0].points;
    SECTION("a perturbation of zero puts the mean shape's box on the marks' box")
    {
        std::mt19937 rng(1);
        const Shape start = fit::perturbedStart(fittingModel(false).frame.mean_shape, truth, {0, 0, 0}, rng);
        const cv::Rect2d a = fit::boundingBox(start), b = fit::boundingBox(truth);
        CHECK(a.x + a.width / 2 == Approx(b.x + b.width / 2));
        CHECK(a.y + a.height / 2 == Approx(b.y + b.height / 2));
    }
    SECTION("eye distance of the Cootes scheme, parsed groups, bad protocol strings")
    {
        const double d = fit::eyeDistance(truth, fit::defaultEyeGroups(58));
        CHECK(d > 80);
        CHECK(d < 160);
        CHECK(fit::parseEyeGroups("10-17,18-25", 58).first.size() == 8);
        CHECK_THROWS_WITH(fit::parseEyeGroups("10-17,18-60", 58), Catch::Contains("0..57"));
        CHECK_THROWS_WITH(fit::defaultEyeGroups(73), Catch::Contains("--eyes"));
        CHECK_THROWS_WITH(fit::parsePerturbation("0.05,0.05"), Catch::Contains("SHIFT,SCALE,DEGREES"));
        CHECK_THROWS_WITH(fit::parsePerturbation("0.05,x,5"), Catch::Contains("not a number"));
    }
    SECTION("the cumulative error distribution")
    {
        const std::string csv = fit::cedCsv({0.03, 0.01, 0.02, 0.08});
        CHECK(csv == "error,fraction\n0.010000,0.250000\n0.020000,0.500000\n0.030000,0.750000\n0.080000,1.000000\n");
        const cv::Mat plot = fit::cedPlot({0.03, 0.01}, 0.05, "test");
        CHECK(plot.type() == CV_8UC3);
    }
}
