// The point regressor (model/fit/point_regressor.h) on the bundled man: trained on his 18
// training photos, it moves starts that are off back towards the marks of his 4 held-out photos.
#include "test_support.h"

#include "detect.h"
#include "error.h"
#include "evaluation.h"
#include "fitter.h"
#include "point_regressor.h"

#include <catch2/catch.hpp>
#include <opencv2/imgproc.hpp>

#include <random>

using namespace aam;

namespace {

struct Marked {
    std::vector<cv::Mat> greys;
    std::vector<Shape> marks;
};

Marked readMarked(const std::vector<AnnotatedImage>& set)
{
    Marked m;
    for (const AnnotatedImage& a : set) {
        m.greys.push_back(loadImage(a.image_path, 1));
        m.marks.push_back(a.points);
    }
    return m;
}

const fit::PointRegressor& cootesRegressor()
{
    static const fit::PointRegressor r = [] {
        const Marked train = readMarked(test::cootesTrain());
        return fit::trainPointRegressor(train.greys, train.marks);
    }();
    return r;
}

}  // namespace

TEST_CASE("the point regressor brings perturbed marks of held-out photos back towards them", "[fit][regressor]")
{
    const fit::PointRegressor& r = cootesRegressor();
    const Marked test = readMarked(test::cootesTest());
    std::mt19937 random(5);
    std::normal_distribution<double> normal(0.0, 1.0);
    double before = 0, after = 0;
    int starts = 0;
    for (std::size_t i = 0; i < test.marks.size(); ++i)
        for (int j = 0; j < 5; ++j) {
            // The whole face 3 px off and every point another 3 px: about a fit from a few photos.
            Shape start = test.marks[i];
            const double dx = 3 * normal(random), dy = 3 * normal(random);
            for (int k = 0; k < pointCount(start); ++k) {
                start[2 * k] += dx + 3 * normal(random);
                start[2 * k + 1] += dy + 3 * normal(random);
            }
            const Shape moved = fit::applyPointRegressor(r, test.greys[i], start);
            before += fit::meanPointError(start, test.marks[i]);
            after += fit::meanPointError(moved, test.marks[i]);
            ++starts;
        }
    before /= starts;
    after /= starts;
    INFO("mean distance to the marks: " << before << " px at the start, " << after << " px after");
    // Measured: 5.15 px -> 2.86 px.
    CHECK(after < 0.65 * before);
    CHECK(after < 3.3);
}

TEST_CASE("the point regressor brings AAM fits of held-out photos closer to their marks", "[fit][regressor]")
{
    Eigen::setNbThreads(1);
    const AamModel& model = test::cootesModel();
    const fit::FitModel fm = fit::buildFitModel(model);
    const fit::PointRegressor& r = cootesRegressor();
    double fitted = 0, regressed = 0;
    for (const AnnotatedImage& a : test::cootesTest()) {
        const cv::Mat grey = loadImage(a.image_path, 1);
        const fit::FitResult fit = fit::fitAutomatic(fm, fit::buildPyramid(fm, grey, a.image_path));
        REQUIRE(fit.converged);
        fitted += fit::meanPointError(fit.points, a.points) / 4;
        regressed += fit::meanPointError(fit::applyPointRegressor(r, grey, fit.points), a.points) / 4;
    }
    INFO("AAM fit " << fitted << " px from the marks, then regressed " << regressed << " px");
    // Measured: 4.04 px -> 3.48 px.
    CHECK(regressed < 0.95 * fitted);
}

TEST_CASE("the point regressor refuses input it cannot learn from", "[fit][regressor]")
{
    const Marked train = readMarked(test::cootesTrain());
    using Catch::Matchers::Contains;
    CHECK_THROWS_WITH(fit::trainPointRegressor({train.greys[0]}, {train.marks[0]}), Contains("at least two marked photos"));
    CHECK_THROWS_WITH(fit::trainPointRegressor({train.greys[0], train.greys[1]}, {train.marks[0]}),
                      Contains("each with its image"));
    cv::Mat colour;
    cv::cvtColor(train.greys[1], colour, cv::COLOR_GRAY2RGB);
    CHECK_THROWS_WITH(fit::trainPointRegressor({train.greys[0], colour}, {train.marks[0], train.marks[1]}),
                      Contains("grey 8-bit"));
    const Shape few = train.marks[1].head(20);
    CHECK_THROWS_WITH(fit::trainPointRegressor({train.greys[0], train.greys[1]}, {train.marks[0], few}),
                      Contains("one point count"));
    CHECK_THROWS_WITH(fit::applyPointRegressor(cootesRegressor(), train.greys[0], few), Contains("has 58 points"));
}
