// The 2D+3D constraint in the fit (FitOptions::shape3d_weight; docs/fitting.md, docs/pose3d.md):
// franck's 20 marked frames give a model with the 3D shape of their marks; his 10 held-out marked
// frames, which neither saw, are fitted from perturbed starts with and without it.
#include "franck_model3d.h"
#include "test_support.h"

#include "evaluation.h"
#include "fit_setup.h"
#include "fitter.h"
#include "model3d.h"

#include <catch2/catch.hpp>

#include <random>

using namespace aam;

namespace {

const AamModel& franckWithShape3d()
{
    static const AamModel model = [] {
        TrainOptions options;
        options.face_width = 60;  // half the default: the test's fits cost a quarter
        return test::franckWithShape3d(options);
    }();
    return model;
}

// RMS distance (pixels) of a shape from the 3D shape's best projection onto it, measured apart
// from the fitter (pose3d::fitView, what `aam fit --json` reports the angles from).
double distanceFromShape3d(const AamModel& model, const Shape& points)
{
    const pose3d::Shape3d shape = pose3d::shapeOf(model.shape3d);
    const Shape projected = pose3d::project(shape, pose3d::fitView(shape, points));
    return std::sqrt((points - projected).squaredNorm() / double(pointCount(points)));
}

struct HeldOutFits {
    double error_px = 0;       // mean over the fits, against the marks
    double from_shape3d = 0;   // mean distance from the 3D shape's projection
    int converged = 0, fits = 0;
};

HeldOutFits fitHeldOut(const fit::FitModel& fm, double shape3d_weight)
{
    const AamModel& model = *fm.model;
    std::mt19937 rng(5);  // the same starts for every weight
    fit::FitOptions options;
    options.shape3d_weight = shape3d_weight;
    HeldOutFits out;
    for (const AnnotatedImage& a : readDataset({test::dataPath("video/franck/heldout")}, true)) {
        const fit::ImagePyramid pyramid = fit::buildPyramid(fm, loadImage(a.image_path, model.channels));
        const Shape start = fit::perturbedStart(model.frame.mean_shape, a.points, {0.05, 0.05, 5}, rng);
        const fit::FitResult r = fit::fitFrom(fm, pyramid, start, options);
        const double error = fit::meanPointError(r.points, a.points), off = distanceFromShape3d(model, r.points);
        INFO(a.name << ", weight " << shape3d_weight << ": " << error << " px from the marks, " << off
                    << " px from the 3D projection, residual " << r.residual);
        CHECK((r.shape3d_rms_px >= 0) == (shape3d_weight > 0));
        out.error_px += error;
        out.from_shape3d += off;
        out.converged += r.converged;
        ++out.fits;
    }
    out.error_px /= out.fits;
    out.from_shape3d /= out.fits;
    return out;
}

}  // namespace

TEST_CASE("the 2D+3D constraint keeps held-out fits on projections of the 3D shape, no farther from the marks",
          "[fit][shape3d]")
{
    const fit::FitModel fm = fit::buildFitModel(franckWithShape3d());
    const HeldOutFits free = fitHeldOut(fm, 0);
    // Weight 30 (sd 0.18 reference pixels at this model's face width 60): measured, the fits end
    // 0.96 px from the projection against 1.14 without, 1.44 px from the marks against 1.46.
    // (At 300 the fit follows the 3D shape off the face: docs/fitting.md.)
    const HeldOutFits held = fitHeldOut(fm, 30);
    INFO("without: " << free.error_px << " px from the marks, " << free.from_shape3d << " px from the 3D projection, "
                     << free.converged << " of " << free.fits << " converged");
    INFO("with weight 30: " << held.error_px << " px from the marks, " << held.from_shape3d
                            << " px from the 3D projection, " << held.converged << " of " << held.fits << " converged");
    // The true shapes are themselves about 1.1-1.5 px off the 3D shape's projections (its
    // reprojection error on the training marks), so the constraint can only pull so far within
    // the 2D modes' shapes without leaving the marks.
    CHECK(held.from_shape3d < 0.9 * free.from_shape3d);
    CHECK(held.error_px < free.error_px + 0.1);
    CHECK(held.converged >= free.converged);
}

TEST_CASE("the 2D+3D constraint's weight is refused for a model without a 3D shape, naming the file", "[fit][shape3d]")
{
    AamModel flat = franckWithShape3d();
    flat.shape3d = {};
    fit::Fitting fitting{fit::buildFitModel(flat), {}};
    CHECK_THROWS_WITH(fit::setShape3dWeight(fitting, flat, "flat.aam", 1),
                      Catch::Contains("flat.aam") && Catch::Contains("no 3D shape"));
    fit::setShape3dWeight(fitting, flat, "flat.aam", 0);
    CHECK(fitting.options.shape3d_weight == 0);
    // The fitter ignores a weight the model cannot use: the fit is the 2D one, point for point.
    const AnnotatedImage a = readDataset({test::dataPath("video/franck/heldout")}, true).front();
    const fit::ImagePyramid pyramid = fit::buildPyramid(fitting.fm, loadImage(a.image_path, flat.channels));
    fit::FitOptions with;
    with.shape3d_weight = 10;
    const fit::FitResult r0 = fit::fitFrom(fitting.fm, pyramid, a.points, {});
    const fit::FitResult r1 = fit::fitFrom(fitting.fm, pyramid, a.points, with);
    CHECK(r1.points == r0.points);
    CHECK(r1.shape3d_rms_px < 0);
}

TEST_CASE("the fits take the 2D+3D constraint's weight the model carries unless told otherwise", "[fit][shape3d]")
{
    AamModel model = franckWithShape3d();
    CHECK(fit::makeFitting(model, "project-out", "luminance").options.shape3d_weight == 0);
    model.shape3d.fit_weight = 20;  // as aam build --3d stores it
    fit::Fitting fitting = fit::makeFitting(model, "project-out", "luminance");
    CHECK(fitting.options.shape3d_weight == 20);
    fit::setShape3dWeight(fitting, model, "built.aam", 0);  // --shape3d-weight 0
    CHECK(fitting.options.shape3d_weight == 0);
    // Without a 3D shape a stray weight would mean nothing: none is taken.
    model.shape3d = {};
    CHECK(fit::makeFitting(model, "project-out", "luminance").options.shape3d_weight == 0);
}
