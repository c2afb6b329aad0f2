// The 3D shape from 2D views (model/pose3d, docs/pose3d.md). Ground truth: a face whose x and y
// are a real marked frame's (franck's held-out frame 30, iBUG 68 points) and whose depth is a
// face's (the middle in front, the jaw's ends behind, the nose out), with three non-rigid modes
// a face makes (the jaw and lower lip opening, the brows rising, the mouth's corners widening),
// seen under random head turns, nods and rolls through a weak-perspective camera, with noise.
#include "shape3d.h"
#include "test_support.h"

#include <catch2/catch.hpp>

#include <Eigen/Dense>
#include <cmath>
#include <random>

using namespace aam;
using namespace aam::pose3d;

namespace {

struct Truth {
    Points3 mean;
    std::vector<Points3> modes;
    double width = 0;
};

// The marks made symmetric (each point and its mirror partner averaged), so that the truth's
// own frame is known: the symmetry plane x = 0.
Shape symmetric(const Shape& marks)
{
    double cx = 0;
    for (int k = 0; k < pointCount(marks); ++k)
        cx += marks[2 * k] / pointCount(marks);
    Shape s = marks;
    for (const auto& [i, j] : mirrorPairs(marks)) {
        s[2 * i] = cx + 0.5 * ((marks[2 * i] - cx) - (marks[2 * j] - cx));
        s[2 * i + 1] = 0.5 * (marks[2 * i + 1] + marks[2 * j + 1]);
    }
    return s;
}

Truth faceOf(const Shape& real_marks)
{
    const Shape marks = symmetric(real_marks);
    const int n = pointCount(marks);
    Truth t;
    t.mean = Points3(3, n);
    double cx = 0, cy = 0, lo = 1e300, hi = -1e300;
    for (int k = 0; k < n; ++k)
        cx += marks[2 * k] / n, cy += marks[2 * k + 1] / n, lo = std::min(lo, marks[2 * k]), hi = std::max(hi, marks[2 * k]);
    t.width = hi - lo;
    const double w = t.width;
    for (int k = 0; k < n; ++k) {
        const double x = marks[2 * k] - cx, y = marks[2 * k + 1] - cy;
        // A rounded face: the sides 0.45 widths behind the middle; the nose (27-35) out.
        double z = 0.45 * w * std::pow(x / (0.5 * w), 2) - 0.1 * w;
        if (k >= 27 && k <= 35)
            z -= (k == 30 ? 0.28 : k <= 30 ? 0.08 * (k - 26) : 0.1) * w;
        t.mean.col(k) << x, y, z;
    }
    auto mode = [&](auto move) {
        Points3 m = Points3::Zero(3, n);
        for (int k = 0; k < n; ++k)
            m.col(k) = move(k);
        return m;
    };
    // The jaw (5-11) and the lower lip (55-59, 64-67) drop; the brows (17-26) rise; the
    // mouth's corners (48, 54, 60, 64) move out.
    t.modes.push_back(mode([&](int k) {
        const bool jaw = k >= 5 && k <= 11, lip = (k >= 55 && k <= 59) || (k >= 65 && k <= 67);
        return Eigen::Vector3d(0, jaw ? 0.12 * w : lip ? 0.15 * w : 0, jaw ? 0.02 * w : 0);
    }));
    t.modes.push_back(mode([&](int k) { return Eigen::Vector3d(0, k >= 17 && k <= 26 ? -0.06 * w : 0, 0); }));
    t.modes.push_back(mode([&](int k) {
        const double side = k == 48 || k == 60 ? -1 : k == 54 || k == 64 ? 1 : 0;
        return Eigen::Vector3d(side * 0.06 * w, side != 0 ? -0.02 * w : 0, 0);
    }));
    return t;
}

struct Seen {
    std::vector<Shape> frames;
    std::vector<Angles> angles;
    std::vector<Eigen::Vector3d> weights;
};

// Turns, nods and rolls up to these (degrees).
struct Spread {
    double yaw = 40, pitch = 25, roll = 20;
};

Seen look(const Truth& t, int count, double noise_px, unsigned seed, Spread spread = {})
{
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> yaw(-spread.yaw, spread.yaw), pitch(-spread.pitch, spread.pitch),
        roll(-spread.roll, spread.roll), scale(0.8, 1.3), weight(-1, 1), shift(-40, 40);
    std::normal_distribution<double> jitter(0, noise_px);
    Seen s;
    for (int f = 0; f < count; ++f) {
        const Angles a{yaw(rng), pitch(rng), roll(rng)};
        const Eigen::Vector3d w(weight(rng), weight(rng), weight(rng));
        Points3 shape = t.mean + w[0] * t.modes[0] + w[1] * t.modes[1] + w[2] * t.modes[2];
        const Eigen::Matrix2Xd p = scale(rng) * rotationOf(a).topRows<2>() * shape;
        const double tx = 320 + shift(rng), ty = 240 + shift(rng);
        Shape frame(2 * p.cols());
        for (int k = 0; k < p.cols(); ++k)
            frame[2 * k] = p(0, k) + tx + jitter(rng), frame[2 * k + 1] = p(1, k) + ty + jitter(rng);
        s.frames.push_back(frame);
        s.angles.push_back(a);
        s.weights.push_back(w);
    }
    return s;
}

double depthOverWidth(const Points3& s)
{
    return (s.row(2).maxCoeff() - s.row(2).minCoeff()) / (s.row(0).maxCoeff() - s.row(0).minCoeff());
}

// The truth with its depth (the mean's and the modes') scaled to a given depth / width.
Truth withDepth(Truth t, double ratio)
{
    const double lambda = ratio / depthOverWidth(t.mean);
    t.mean.row(2) *= lambda;
    for (Points3& m : t.modes)
        m.row(2) *= lambda;
    return t;
}

double angleGap(double a, double b) { return std::fabs(std::remainder(a - b, 360.0)); }

}  // namespace

TEST_CASE("3D shape: a face seen turning, nodding and rolling gives back its rotations and shape",
          "[pose3d]")
{
    const Shape marks = readPts(test::dataPath("video/franck/heldout/frame_00030.pts"));
    const Truth truth = faceOf(marks);
    const Seen seen = look(truth, 120, 0.5, 7);
    const Recovery r = recoverShape3d(seen.frames, mirrorPairs(marks));
    INFO("reprojection " << r.rms_px << " px (rigid " << r.rigid_rms_px << "), depth condition " << r.depth_condition
                          << ", depth scaled by the prior " << r.depth_scale);
    CHECK(r.rms_px < 0.8);
    CHECK(r.rigid_rms_px > 2 * r.rms_px);  // the modes are needed and found
    // Turns of +-40 degrees pin the depth: the depth prior leaves this face, deeper than its
    // mean face (0.73 of the width against 0.57), as the views have it.
    CHECK(std::fabs(r.depth_scale - 1) < 0.01);
    // The recovered face's own frame against the truth's: the rotation between them (the truth
    // is symmetric about x = 0 too, so it is near the identity; the pitch's zero is the frames'
    // mean nod by convention, so it is taken out) and the scale.
    Eigen::Matrix3d cross = r.shape.mean * truth.mean.transpose();
    Eigen::JacobiSVD<Eigen::Matrix3d> svd(cross, Eigen::ComputeFullU | Eigen::ComputeFullV);
    Eigen::Matrix3d align = svd.matrixU() * svd.matrixV().transpose();  // truth frame -> recovered
    REQUIRE(align.determinant() > 0);                                 // not the depth-reversed face
    const double c = svd.singularValues().sum() / truth.mean.squaredNorm();
    const Points3 truth_in_recovered = c * align * truth.mean;
    const double shape_rms = std::sqrt((truth_in_recovered - r.shape.mean).colwise().squaredNorm().mean());
    INFO("shape off by " << shape_rms / (c * truth.width) * 100 << "% of the face's width");
    CHECK(shape_rms < 0.03 * c * truth.width);
    double yaw = 0, pitch = 0, roll = 0;
    for (std::size_t f = 0; f < seen.frames.size(); ++f) {
        const Angles got = anglesOf(r.views[f].rotation * align);
        yaw += angleGap(got.yaw, seen.angles[f].yaw) / double(seen.frames.size());
        pitch += angleGap(got.pitch, seen.angles[f].pitch) / double(seen.frames.size());
        roll += angleGap(got.roll, seen.angles[f].roll) / double(seen.frames.size());
    }
    INFO("mean angle errors: yaw " << yaw << ", pitch " << pitch << ", roll " << roll << " degrees");
    CHECK(yaw < 1.5);
    CHECK(pitch < 1.5);
    CHECK(roll < 1.5);
    // In its own frame, yaw 0 faces the camera: the angles as recovered, no alignment.
    double own_yaw = 0, own_roll = 0;
    for (std::size_t f = 0; f < seen.frames.size(); ++f) {
        const Angles got = anglesOf(r.views[f].rotation);
        own_yaw += angleGap(got.yaw, seen.angles[f].yaw) / double(seen.frames.size());
        own_roll += angleGap(got.roll, seen.angles[f].roll) / double(seen.frames.size());
    }
    INFO("in the face's own frame: yaw off " << own_yaw << ", roll off " << own_roll << " degrees");
    CHECK(own_yaw < 2.0);
    CHECK(own_roll < 2.0);
}

TEST_CASE("3D shape: a mirrored view turns the other way, and a single frame's pose is fitted", "[pose3d]")
{
    const Shape marks = readPts(test::dataPath("video/franck/heldout/frame_00030.pts"));
    const Truth truth = faceOf(marks);
    const Seen seen = look(truth, 80, 0.5, 11);
    const auto mirror = mirrorPairs(marks);
    const Recovery r = recoverShape3d(seen.frames, mirror);
    const Seen fresh = look(truth, 40, 0.5, 12);
    double worst = 0;
    for (std::size_t f = 0; f < fresh.frames.size(); ++f) {
        const View v = fitView(r.shape, fresh.frames[f]);
        CHECK(v.rms_px < 1.2);
        // The frame mirrored left-right, its points renumbered as the mirror's: the yaw and the
        // roll change sign.
        Shape flipped(fresh.frames[f].size());
        for (const auto& [i, j] : mirror) {
            flipped[2 * j] = 640 - fresh.frames[f][2 * i];
            flipped[2 * j + 1] = fresh.frames[f][2 * i + 1];
        }
        const View m = fitView(r.shape, flipped);
        const Angles a = anglesOf(v.rotation), b = anglesOf(m.rotation);
        worst = std::max({worst, std::fabs(a.yaw + b.yaw), std::fabs(a.roll + b.roll)});
    }
    INFO("mirror: yaw and roll sums at most " << worst << " degrees");
    CHECK(worst < 3.0);
}

TEST_CASE("3D shape: views that cannot give a shape are refused", "[pose3d]")
{
    const Shape marks = readPts(test::dataPath("video/franck/heldout/frame_00030.pts"));
    CHECK_THROWS_WITH(recoverShape3d({marks, marks}, mirrorPairs(marks)), Catch::Contains("at least 3 frames"));
    CHECK_THROWS_WITH(recoverShape3d({marks, marks, marks, marks}, mirrorPairs(marks)),
                      Catch::Contains("same view"));
}

TEST_CASE("3D shape: views that barely turn take a face's depth from the prior",
          "[pose3d]")
{
    const Shape marks = readPts(test::dataPath("video/franck/heldout/frame_00030.pts"));
    const auto mirror = mirrorPairs(marks);
    RecoveryOptions alone;
    alone.depth_prior = 0;
    // A face a little deeper than the prior's mean face (0.57), as a real one may be, turning
    // and nodding at most 5 degrees: the views alone leave its depth loose (the bas-relief
    // ambiguity), the prior brings it near.
    const Truth shallow_turns = withDepth(faceOf(marks), 0.65);
    for (unsigned seed = 21; seed < 24; ++seed) {
        const Seen seen = look(shallow_turns, 60, 0.5, seed, {5, 5, 20});
        const Recovery loose = recoverShape3d(seen.frames, mirror, alone);
        const Recovery held = recoverShape3d(seen.frames, mirror);
        const double truth = depthOverWidth(shallow_turns.mean), views_alone = depthOverWidth(loose.shape.mean),
                     with_prior = depthOverWidth(held.shape.mean);
        INFO("seed " << seed << ": depth / width: truth " << truth << ", the views alone " << views_alone
                     << " (condition " << loose.depth_condition << ", " << loose.rms_px << " px), with the prior "
                     << with_prior << " (scaled by " << held.depth_scale << ", " << held.distinct_views
                     << " distinct views, " << held.rms_px << " px)");
        CHECK(std::fabs(std::log(views_alone / truth)) > 0.3);
        CHECK(std::fabs(std::log(with_prior / truth)) < 0.15);
        CHECK(held.rms_px < 1.1 * loose.rms_px);  // the data hardly tell the two depths apart
    }
}
