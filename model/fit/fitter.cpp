#include "fitter.h"

#include "error.h"
#include "model3d.h"
#include "texture.h"

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <opencv2/imgproc.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <optional>

namespace aam::fit {

namespace {

using Clock = std::chrono::steady_clock;

double msSince(Clock::time_point start)
{
    return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

// Bilinear read of a float image, coordinates clamped to the image (pixel centres at integers).
// NaN (a warp of points beyond float range) reads the corner: std::clamp would pass it on to an
// int conversion, which is undefined.
inline void sampleClamped(const cv::Mat& image, int channels, float x, float y, float* out)
{
    x = x >= 0 ? std::min(x, float(image.cols - 1)) : 0.0f;
    y = y >= 0 ? std::min(y, float(image.rows - 1)) : 0.0f;
    const int x0 = std::min(int(x), image.cols - 2 < 0 ? 0 : image.cols - 2);
    const int y0 = std::min(int(y), image.rows - 2 < 0 ? 0 : image.rows - 2);
    const int x1 = std::min(x0 + 1, image.cols - 1), y1 = std::min(y0 + 1, image.rows - 1);
    const float fx = x - float(x0), fy = y - float(y0);
    const float* r0 = image.ptr<float>(y0);
    const float* r1 = image.ptr<float>(y1);
    for (int c = 0; c < channels; ++c) {
        const float top = r0[x0 * channels + c] + fx * (r0[x1 * channels + c] - r0[x0 * channels + c]);
        const float bottom = r1[x0 * channels + c] + fx * (r1[x1 * channels + c] - r1[x0 * channels + c]);
        out[c] = top + fy * (bottom - top);
    }
}

// Bilinear read where the four neighbours are known to be inside the image.
// `stride` is the image's row length in floats.
inline void sampleInside(const float* image, std::size_t stride, int channels, float x, float y, float* out)
{
    const int x0 = int(x), y0 = int(y);
    const float fx = x - float(x0), fy = y - float(y0);
    const float* r0 = image + std::size_t(y0) * stride + std::size_t(x0 * channels);
    const float* r1 = r0 + stride;
    for (int c = 0; c < channels; ++c) {
        const float top = r0[c] + fx * (r0[channels + c] - r0[c]);
        const float bottom = r1[c] + fx * (r1[channels + c] - r1[c]);
        out[c] = top + fy * (bottom - top);
    }
}

// The affine map of one triangle from a level's reference frame to the photo: p' = o + M (p - v0).
struct Affine {
    double m00, m01, m10, m11, ox, oy, vx, vy;
    void apply(double x, double y, double& outx, double& outy) const
    {
        outx = ox + m00 * (x - vx) + m01 * (y - vy);
        outy = oy + m10 * (x - vx) + m11 * (y - vy);
    }
};

// The 2D+3D constraint's terms for one iteration's solve: added to the Hessian and to the
// right-hand side of the shape parameters' normal equations.
struct ShapePull {
    Eigen::MatrixXd hessian;
    Eigen::VectorXd rhs;
};

// The 2D+3D constraint (Xiao, Baker, Matthews and Kanade, CVPR 2004): the model's 3D shape seen
// by a weak-perspective view that follows the fit. Its 9 parameters (translation 2, scale,
// rotation 3, the non-rigid weights) are the 3D half of the joint optimisation: fitted to the
// start (pose3d::fitView), then one Gauss-Newton step after each 2D update; the non-rigid
// weights are held within 3 sd, as the 2D modes are.
class Shape3dConstraint {
public:
    static constexpr int kRigid = 6;

    Shape3dConstraint(const Shape3dModel& model, const Shape& points) : shape_(pose3d::shapeOf(model))
    {
        view_ = pose3d::fitView(shape_, points);
        clampWeights();
    }

    int parameters() const { return kRigid + int(shape_.modes.size()); }

    // The projection (photo pixels) and its derivatives by the view's parameters (2n x 9).
    void linearise(Shape& projection, Eigen::MatrixXd& jacobian) const
    {
        const Eigen::Matrix3Xd camera = view_.rotation * shape_.shapeFor(view_.weights);
        const int n = int(camera.cols());
        const double s = view_.scale;
        projection = Shape(2 * n);
        jacobian = Eigen::MatrixXd::Zero(2 * n, parameters());
        for (int j = 0; j < n; ++j) {
            const double cx = camera(0, j), cy = camera(1, j), cz = camera(2, j);
            projection[2 * j] = s * cx + view_.translation.x();
            projection[2 * j + 1] = s * cy + view_.translation.y();
            auto x = jacobian.row(2 * j), y = jacobian.row(2 * j + 1);
            x[0] = 1, y[1] = 1;                 // translation
            x[2] = cx, y[2] = cy;               // scale
            x[3] = 0, y[3] = -s * cz;           // a small turn about the camera's x (a nod),
            x[4] = s * cz, y[4] = 0;            // its y (a turn) and
            x[5] = -s * cy, y[5] = s * cx;      // its z (a roll): the depth is what 2D lacks
        }
        for (std::size_t k = 0; k < shape_.modes.size(); ++k) {
            const Eigen::Matrix2Xd moved = s * view_.rotation.topRows<2>() * shape_.modes[k];
            jacobian.col(kRigid + Eigen::Index(k)) = Eigen::Map<const Eigen::VectorXd>(moved.data(), moved.size());
        }
    }

    // One Gauss-Newton step of the view towards `points` (photo pixels), with fitView's light
    // ridge on the non-rigid weights.
    void follow(const Shape& points)
    {
        Shape projection;
        Eigen::MatrixXd jacobian;
        linearise(projection, jacobian);
        Eigen::MatrixXd normal = jacobian.transpose() * jacobian;
        normal.diagonal().tail(Eigen::Index(shape_.modes.size())).array() += 0.01 * view_.scale * view_.scale;
        const Eigen::VectorXd step = normal.ldlt().solve(jacobian.transpose() * (points - projection));
        if (!step.allFinite())
            return;
        view_.translation += step.head<2>();
        view_.scale += step[2];
        const Eigen::Vector3d turn = step.segment<3>(3);
        if (turn.norm() > 0)
            view_.rotation = Eigen::AngleAxisd(turn.norm(), turn.normalized()).toRotationMatrix() * view_.rotation;
        view_.weights += step.tail(Eigen::Index(shape_.modes.size()));
        clampWeights();
    }

    // How far a shape is from the 3D shape's best projection onto it (RMS over points, pixels).
    double distance(const Shape& points) const
    {
        pose3d::View view = pose3d::fitView(shape_, points);
        view.weights = withinBounds(view.weights);
        return std::sqrt((points - pose3d::project(shape_, view)).squaredNorm() / double(pointCount(points)));
    }

private:
    // The non-rigid weights held within 3 sd, as the 2D modes are.
    Eigen::VectorXd withinBounds(const Eigen::VectorXd& weights) const
    {
        return weights.cwiseMax(-3 * shape_.mode_sd).cwiseMin(3 * shape_.mode_sd);
    }
    void clampWeights() { view_.weights = withinBounds(view_.weights); }

    pose3d::Shape3d shape_;
    pose3d::View view_;
};

// The state of one level's iterations.
class LevelFit {
public:
    LevelFit(const FitModel& fm, const FitLevel& level, const cv::Mat& image, double image_scale)
        : fm_(fm), level_(level), image_(image), image_scale_(image_scale),
          affine_(level.triangle_pixels.size()), warped_(level.values()), error_(level.values())
    {
    }

    // Samples the photo at every reference pixel through the warp onto `points` (photo pixels).
    // Returns the share of pixels that fell outside the photo.
    double warp(const Shape& points)
    {
        const auto& tris = fm_.model->frame.triangles;
        const int k = level_.channels;
        const float w = float(image_.cols - 1), h = float(image_.rows - 1);
        const float* pixels = image_.ptr<float>();
        const std::size_t stride = image_.step1();
        long outside = 0;
        for (std::size_t t = 0; t < tris.size(); ++t) {
            const Triangle& tri = tris[t];
            const double* inv = level_.edge_inverse[t].data();
            const double px0 = points[2 * tri[0]] * image_scale_, py0 = points[2 * tri[0] + 1] * image_scale_;
            const double d1x = points[2 * tri[1]] * image_scale_ - px0, d1y = points[2 * tri[1] + 1] * image_scale_ - py0;
            const double d2x = points[2 * tri[2]] * image_scale_ - px0, d2y = points[2 * tri[2] + 1] * image_scale_ - py0;
            Affine& a = affine_[t];
            a.m00 = d1x * inv[0] + d2x * inv[2];
            a.m01 = d1x * inv[1] + d2x * inv[3];
            a.m10 = d1y * inv[0] + d2y * inv[2];
            a.m11 = d1y * inv[1] + d2y * inv[3];
            a.ox = px0;
            a.oy = py0;
            a.vx = level_.mesh[2 * tri[0]];
            a.vy = level_.mesh[2 * tri[0] + 1];
            const TriangleSpan span = level_.triangle_pixels[t];
            if (span.count == 0)
                continue;
            // The map as p' = A p + b in float: the photo's pixel grid needs no more.
            const float ax = float(a.m00), bx = float(a.m01), cx = float(a.ox - a.m00 * a.vx - a.m01 * a.vy);
            const float ay = float(a.m10), by = float(a.m11), cy = float(a.oy - a.m10 * a.vx - a.m11 * a.vy);
            const bool inside = triangleInside(points, tri);
            float* out = warped_.data() + Eigen::Index(span.first) * k;
            for (int i = span.first; i < span.first + span.count; ++i, out += k) {
                const LevelPixel& p = level_.pixels[std::size_t(i)];
                const float x = ax * float(p.x) + bx * float(p.y) + cx;
                const float y = ay * float(p.x) + by * float(p.y) + cy;
                if (inside) {
                    sampleInside(pixels, stride, k, x, y, out);
                } else {
                    outside += (x < 0 || y < 0 || x > w || y > h);
                    sampleClamped(image_, k, x, y, out);
                }
            }
        }
        return double(outside) / double(level_.pixels.size());
    }

    // Whether a triangle's corners (and so all its pixels) lie where bilinear reads need no clamp.
    bool triangleInside(const Shape& points, const Triangle& tri) const
    {
        const double limit_x = image_.cols - 1.001, limit_y = image_.rows - 1.001;
        for (int v : tri) {
            const double x = points[2 * v] * image_scale_, y = points[2 * v + 1] * image_scale_;
            if (!(x >= 0 && y >= 0 && x < limit_x && y < limit_y))
                return false;
        }
        return true;
    }

    // Normalises the warped texture to zero mean and unit variance, as the template is, and
    // forms the error image against it. (Training divides by the correlation with the mean
    // instead; near a fit the two agree, and far from one the correlation can vanish or turn
    // negative, which would blow the step up or flip it.) False for a flat texture.
    bool error()
    {
        const float beta = warped_.mean();
        const float sd = std::sqrt((warped_.array() - beta).square().mean());
        if (!(sd > 1e-3f))
            return false;
        error_ = ((warped_.array() - beta) / sd).matrix() - level_.mean;
        return true;
    }

    // RMS of the error with the normalisation and the appearance taken out (the projection's
    // basis is orthonormal, so what is left is |E|^2 - |U^T E|^2).
    double residual() const
    {
        const VecF along = level_.projected.transpose() * error_;
        const double left = double(error_.squaredNorm()) - double(along.squaredNorm());
        return std::sqrt(std::max(left, 0.0) / double(level_.values()));
    }

    // The shape prior turns Gauss-Newton into (H + s2 D) dp = SD^T E + s2 D p: D the modes'
    // precisions, p the current shape's mode coordinates, s2 the error's variance (the residual
    // squared), so weakly seen modes stay near the training shapes instead of running away.
    Eigen::VectorXd solveProjectOut(const Eigen::VectorXd& current, double error_variance,
                                    const ShapePull* pull) const
    {
        return withPrior(level_.project_out_hessian, (level_.project_out_sd_t * error_).cast<double>(), current,
                         error_variance, pull);
    }

    // The simultaneous solve: the appearance of this iteration (lambda = A^T E) shapes the
    // template whose gradient gives the steepest-descent images; the appearance is then taken out
    // of them exactly (the Schur complement of the joint shape-and-appearance Gauss-Newton step).
    Eigen::VectorXd solveSimultaneous(const Eigen::VectorXd& current, double error_variance,
                                      const ShapePull* pull) const
    {
        const VecF lambda = level_.modes.transpose() * error_;
        const VecF gx = level_.mean_gradient_x + level_.modes_gradient_x * lambda;
        const VecF gy = level_.mean_gradient_y + level_.modes_gradient_y * lambda;
        MatF sd = gx.asDiagonal() * level_.jacobian_x;
        sd.noalias() += gy.asDiagonal() * level_.jacobian_y;
        const MatF along = level_.projected.transpose() * sd;
        sd.noalias() -= level_.projected * along;
        return withPrior((sd.transpose() * sd).cast<double>(), (sd.transpose() * error_).cast<double>(), current,
                         error_variance, pull);
    }

    // The similarity that aligns a photo shape with the reference frame's mean shape.
    Similarity toFrame(const Shape& points) const
    {
        const AamModel& m = *fm_.model;
        return alignSimilarity(points, m.frame.mean_shape, m.point_weights);
    }

    // A photo shape's coordinates in this level's basis, brought to the reference frame by
    // `to_frame` (the current shape's: a second shape so placed keeps its pose against it).
    Eigen::VectorXd coordinatesIn(const Similarity& to_frame, const Shape& points) const
    {
        const AamModel& m = *fm_.model;
        return level_.shape_basis.transpose() * ((applySimilarity(to_frame, points) - m.shape.mean) * level_.scale);
    }

    // The 2D+3D penalty c |x(p - dp) - (projection + J dq)|^2, the 3D view's step dq taken out
    // (its Schur complement): c |Q (r - B dp)|^2, with r the current shape less the projection,
    // B the level's shape basis, J the projection's derivatives by the view and Q the projector
    // away from them. So the 2D shape moves freely wherever the 3D shape can follow (pose, turns,
    // its own modes) and pays only for what no view of it makes. Everything in this level's
    // pixels, brought from the photo by `to_frame`; c = weight (reference pixels^-2) over the
    // level's scale squared.
    ShapePull shape3dPull(const Similarity& to_frame, const Shape& points, const Shape& projection,
                          const Eigen::MatrixXd& jacobian, double c_reference) const
    {
        const double sc = level_.scale;
        const Eigen::VectorXd r = sc * (applySimilarity(to_frame, points) - applySimilarity(to_frame, projection));
        const Similarity turn{to_frame.a, to_frame.b, 0, 0};
        Eigen::MatrixXd j(jacobian.rows(), jacobian.cols());
        for (Eigen::Index k = 0; k < jacobian.cols(); ++k)
            j.col(k) = sc * applySimilarity(turn, Shape(jacobian.col(k)));
        const Eigen::MatrixXd m = level_.shape_basis.transpose() * j;
        Eigen::MatrixXd jtj = j.transpose() * j;
        jtj.diagonal().array() += 1e-9 * jtj.diagonal().maxCoeff();
        const Eigen::LDLT<Eigen::MatrixXd> n(jtj);
        const double c = c_reference / (sc * sc);
        ShapePull pull;
        pull.hessian = -c * (m * n.solve(m.transpose()));
        pull.hessian.diagonal().array() += c;
        pull.rhs = c * (level_.shape_basis.transpose() * r - m * n.solve(j.transpose() * r));
        return pull;
    }

    // The inverse-compositional update: the reference mesh moved by -dp, mapped through the
    // current warp; each vertex takes the mean of its triangles' maps (Matthews and Baker).
    Shape compose(const Eigen::VectorXd& dp) const { return composeMoved(level_.mesh - level_.shape_basis * dp); }

    Shape composeMoved(const Eigen::VectorXd& moved) const
    {
        const int points = fm_.pointCount();
        Shape out(2 * points);
        for (int v = 0; v < points; ++v) {
            double sx = 0, sy = 0;
            const auto& around = fm_.vertex_triangles[std::size_t(v)];
            for (int t : around) {
                double x, y;
                affine_[std::size_t(t)].apply(moved[2 * v], moved[2 * v + 1], x, y);
                sx += x;
                sy += y;
            }
            out[2 * v] = sx / double(around.size()) / image_scale_;
            out[2 * v + 1] = sy / double(around.size()) / image_scale_;
        }
        return out;
    }

private:
    // The update dp leaves the shape at about p - dp: the shape prior's Gaussian term
    // |p - dp|^2_D adds D to the Hessian's diagonal and D p to the right-hand side; the 2D+3D
    // pull (shape3dPull) adds its own.
    Eigen::VectorXd withPrior(Eigen::MatrixXd hessian, Eigen::VectorXd rhs, const Eigen::VectorXd& current,
                              double error_variance, const ShapePull* pull) const
    {
        const Eigen::VectorXd d = level_.parameter_precision * error_variance;
        hessian.diagonal() += d;
        rhs += d.cwiseProduct(current);
        if (pull) {
            hessian += pull->hessian;
            rhs += pull->rhs;
        }
        return hessian.ldlt().solve(rhs);
    }

    const FitModel& fm_;
    const FitLevel& level_;
    const cv::Mat& image_;
    double image_scale_;  // photo pixels -> this pyramid level's pixels
    std::vector<Affine> affine_;
    VecF warped_, error_;

public:
    const VecF& warped() const { return warped_; }
};

}  // namespace

Shape nearestModelShape(const FitModel& fm, const Shape& points)
{
    const AamModel& m = *fm.model;
    const Similarity to_frame = alignSimilarity(points, m.frame.mean_shape, m.point_weights);
    Vec b = m.shape.basis.transpose() * (applySimilarity(to_frame, points) - m.shape.mean);
    b = b.cwiseMax(-3 * fm.shape_sd).cwiseMin(3 * fm.shape_sd);
    return applySimilarity(inverseSimilarity(to_frame), m.shape.mean + m.shape.basis * b);
}

namespace {

// Photo pixels per reference pixel for a shape (RMS spread about the centroid, against the mean).
double shapeScale(const Shape& mean, const Shape& points)
{
    return rmsRadius(points) / rmsRadius(mean);
}

// The pyramid level whose face is at least as fine as the reference frame's at this level.
int pyramidLevelFor(const FitModel& fm, const FitLevel& level, const ImagePyramid& pyramid, const Shape& points)
{
    const double ratio = shapeScale(fm.model->frame.mean_shape, points) / level.scale;
    return std::clamp(int(std::floor(std::log2(std::max(ratio, 1e-6)))), 0, int(pyramid.levels.size()) - 1);
}

double maxMove(const Shape& a, const Shape& b)
{
    double worst = 0;
    for (int k = 0; k < pointCount(a); ++k)
        worst = std::max(worst, std::hypot(a[2 * k] - b[2 * k], a[2 * k + 1] - b[2 * k + 1]));
    return worst;
}

}  // namespace

Solver parseSolver(const std::string& name)
{
    if (name == "project-out")
        return Solver::ProjectOut;
    if (name == "simultaneous")
        return Solver::Simultaneous;
    fail("unknown solver '" + name + "' (project-out or simultaneous)");
}

const char* solverName(Solver solver)
{
    return solver == Solver::ProjectOut ? "project-out" : "simultaneous";
}

ImagePyramid buildPyramid(const FitModel& fm, const cv::Mat& photo, const std::string& what)
{
    if (photo.empty())
        fail(what + ": the image is empty");
    if (photo.depth() != CV_8U)
        fail(what + ": the image is not 8-bit");
    if (photo.channels() != fm.model->channels)
        fail(what + ": the image has " + std::to_string(photo.channels()) + " channels, the model " +
             std::to_string(fm.model->channels) + (fm.model->channels == 3 ? " (a colour model)" : " (a grey model)"));
    ImagePyramid pyramid;
    cv::Mat fit_values;
    if (photo.channels() == 3 && fm.fit_channels == FitChannels::Luminance)
        cv::cvtColor(photo, fit_values, cv::COLOR_RGB2GRAY);
    else
        fit_values = photo;
    cv::Mat level;
    fit_values.convertTo(level, CV_32F);
    pyramid.levels.push_back(level);
    while (pyramid.levels.size() < 5 && std::min(level.cols, level.rows) >= 32) {
        cv::Mat next;
        cv::pyrDown(level, next);
        pyramid.levels.push_back(next);
        level = next;
    }
    return pyramid;
}

bool withinStartReach(const Shape& points, int width, int height)
{
    for (int k = 0; k < pointCount(points); ++k) {
        const double x = points[2 * k], y = points[2 * k + 1];
        if (!(x >= -width && x <= 2.0 * width && y >= -height && y <= 2.0 * height))
            return false;
    }
    return true;
}

namespace {

FitResult lostAtOnce(const char* reason, const Shape& points, Clock::time_point begin)
{
    FitResult result;
    result.reason = reason;
    result.points = points;
    result.residual = std::numeric_limits<double>::infinity();
    result.times.total = msSince(begin);
    return result;
}

}  // namespace

FitResult fitFrom(const FitModel& fm, const ImagePyramid& pyramid, const Shape& start, const FitOptions& options)
{
    const auto begin = Clock::now();
    if (start.size() != 2 * fm.pointCount())
        fail("the start has " + std::to_string(start.size() / 2) + " points, the model " +
             std::to_string(fm.pointCount()));
    if (!start.allFinite())
        fail("the start shape has a coordinate that is not a number");
    if (pyramid.levels.empty())
        fail("fit: no image");
    if (!withinStartReach(start, pyramid.width(), pyramid.height()))
        return lostAtOnce("the start lies far outside the photo", start, begin);
    FitResult result;
    Shape points = nearestModelShape(fm, start);
    double residual = 0;
    // The 2D+3D constraint, for a model with a 3D shape only.
    std::optional<Shape3dConstraint> constraint;
    Shape projection;
    Eigen::MatrixXd projection_jacobian;
    if (options.shape3d_weight > 0 && !fm.model->shape3d.empty()) {
        const auto t3 = Clock::now();
        constraint.emplace(fm.model->shape3d, points);
        result.times.shape3d += msSince(t3);
    }
    const std::size_t end = options.last_level < 0 ? fm.levels.size()
                                                   : std::min(fm.levels.size(), std::size_t(options.last_level) + 1);
    for (std::size_t l = std::size_t(std::max(0, options.first_level)); l < end; ++l) {
        const FitLevel& level = fm.levels[l];
        const int halvings = pyramidLevelFor(fm, level, pyramid, points);
        LevelFit fit(fm, level, pyramid.levels[std::size_t(halvings)], std::ldexp(1.0, -halvings));
        const int cap = options.max_iterations.empty()
                            ? 20
                            : options.max_iterations[std::min(l, options.max_iterations.size() - 1)];
        result.settled = false;
        for (int it = 0; it < cap; ++it) {
            auto t0 = Clock::now();
            const double outside = fit.warp(points);
            result.times.warp += msSince(t0);
            t0 = Clock::now();
            const bool correlated = fit.error();
            result.times.error += msSince(t0);
            if (outside > 0.5 || !correlated) {
                result.reason = outside > 0.5 ? "the face left the photo" : "the photo is flat where the face should be";
                result.points = points;
                result.residual = std::numeric_limits<double>::infinity();
                result.times.total = msSince(begin);
                return result;
            }
            t0 = Clock::now();
            residual = fit.residual();
            const Similarity to_frame = fit.toFrame(points);
            const Eigen::VectorXd current = fit.coordinatesIn(to_frame, points);
            ShapePull pull;
            if (constraint) {
                const auto t3 = Clock::now();
                constraint->linearise(projection, projection_jacobian);
                // Weighted by the error's variance, as the shape prior is (not by prior_weight:
                // the two are set apart).
                pull = fit.shape3dPull(to_frame, points, projection, projection_jacobian,
                                       options.shape3d_weight * residual * residual);
                result.times.shape3d += msSince(t3);
            }
            const double error_variance = options.prior_weight * residual * residual;
            const ShapePull* with_pull = constraint ? &pull : nullptr;
            const Eigen::VectorXd dp = options.solver == Solver::ProjectOut
                                           ? fit.solveProjectOut(current, error_variance, with_pull)
                                           : fit.solveSimultaneous(current, error_variance, with_pull);
            result.times.solve += msSince(t0);
            t0 = Clock::now();
            const Shape next = nearestModelShape(fm, fit.compose(dp));
            result.times.update += msSince(t0);
            if (constraint) {
                const auto t3 = Clock::now();
                constraint->follow(next);
                result.times.shape3d += msSince(t3);
            }
            ++result.iterations;
            const double moved = maxMove(points, next);
            points = next;
            if (!std::isfinite(moved)) {
                result.reason = "the fit diverged";
                result.points = points;
                result.residual = std::numeric_limits<double>::infinity();
                result.times.total = msSince(begin);
                return result;
            }
            if (moved < options.tolerance_px) {
                result.settled = true;
                break;
            }
        }
    }
    result.points = points;
    result.residual = residual;
    if (constraint)
        result.shape3d_rms_px = constraint->distance(points);
    result.converged = residual <= options.lost_residual;
    if (!result.converged) {
        char why[200];
        std::snprintf(why, sizeof why,
                      "residual %.3f is beyond %.3f: the model explains %.0f%% of the texture where the face should be",
                      residual, options.lost_residual, 100 * (1 - std::min(1.0, residual * residual)));
        result.reason = why;
    }
    result.times.total = msSince(begin);
    return result;
}

VecF warpToReference(const FitModel& fm, std::size_t level_index, const ImagePyramid& pyramid, const Shape& points)
{
    const FitLevel& level = fm.levels.at(level_index);
    const int halvings = pyramidLevelFor(fm, level, pyramid, points);
    LevelFit fit(fm, level, pyramid.levels[std::size_t(halvings)], std::ldexp(1.0, -halvings));
    fit.warp(points);
    return fit.warped();
}

Shape placeInBox(const Shape& shape, const cv::Rect2d& box)
{
    const cv::Rect2d from = boundingBox(shape);
    const double scale = 0.5 * (box.width / from.width + box.height / from.height);
    const double fx = from.x + from.width / 2, fy = from.y + from.height / 2;
    const double bx = box.x + box.width / 2, by = box.y + box.height / 2;
    Shape out(shape.size());
    for (int k = 0; k < pointCount(shape); ++k) {
        out[2 * k] = bx + scale * (shape[2 * k] - fx);
        out[2 * k + 1] = by + scale * (shape[2 * k + 1] - fy);
    }
    return out;
}

Shape meanShapeInBox(const AamModel& model, const cv::Rect2d& box)
{
    return placeInBox(model.frame.mean_shape, box);
}

FittedParams paramsFor(const AamModel& model, const cv::Mat& photo, const Shape& points)
{
    return paramsOf(model, photo, points, true);
}

}  // namespace aam::fit
