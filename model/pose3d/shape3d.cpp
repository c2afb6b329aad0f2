#include "shape3d.h"

#include "error.h"

#include <Eigen/Dense>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>
#include <tuple>

namespace aam::pose3d {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDegrees = 180.0 / kPi;

using Mat23 = Eigen::Matrix<double, 2, 3>;
using Points2 = Eigen::Matrix2Xd;

Points2 asPoints(const Shape& s)
{
    const int n = pointCount(s);
    Points2 p(2, n);
    for (int k = 0; k < n; ++k)
        p(0, k) = s[2 * k], p(1, k) = s[2 * k + 1];
    return p;
}

// The nearest 2 x 3 matrix with orthonormal rows times a scale: the weak-perspective camera
// closest to an unconstrained affine one. That is the polar factor (A A^T)^(-1/2) A with the scale
// the mean of A's two singular values, in closed form for the 2 x 2 square root (an SVD of A,
// called once a frame and iteration, gives the same and cost this file half its compile time).
void nearestCamera(const Mat23& affine, double& scale, Eigen::Matrix3d& rotation)
{
    const Eigen::Matrix2d m = affine * affine.transpose();
    const double root_det = std::sqrt(std::max(m.determinant(), 0.0)), trace = m.trace();
    Mat23 top;
    if (root_det > 1e-12 * trace) {
        // sqrt(M) = (M + sqrt(det M) I) / t with t = sqrt(tr M + 2 sqrt(det M)); det sqrt(M) = sqrt(det M).
        const double t = std::sqrt(trace + 2 * root_det);
        const Eigen::Matrix2d root = (m + root_det * Eigen::Matrix2d::Identity()) / t;
        Eigen::Matrix2d inverse_root;
        inverse_root << root(1, 1), -root(0, 1), -root(1, 0), root(0, 0);
        top = inverse_root / root_det * affine;
        scale = 0.5 * t;  // tr sqrt(M) / 2
    } else {
        // Rank one or zero (every point on a line): any orthonormal completion of the one row.
        Eigen::Vector3d r0 = affine.row(0).norm() >= affine.row(1).norm() ? affine.row(0).transpose()
                                                                           : affine.row(1).transpose();
        r0 = r0.norm() > 0 ? r0.normalized() : Eigen::Vector3d::UnitX();
        Eigen::Vector3d r1 = r0.unitOrthogonal();
        top.row(0) = r0.transpose(), top.row(1) = r1.transpose();
        scale = 0.5 * std::sqrt(trace);
    }
    rotation.row(0) = top.row(0);
    rotation.row(1) = top.row(1);
    rotation.row(2) = top.row(0).cross(top.row(1));
}

Points3 deformed(const Shape3d& shape, const Eigen::VectorXd& weights)
{
    Points3 s = shape.mean;
    for (int k = 0; k < int(shape.modes.size()) && k < int(weights.size()); ++k)
        s += weights[k] * shape.modes[std::size_t(k)];
    return s;
}

// One frame: the camera for the current weights, then the weights for that camera, a few
// times. `centred`: the frame's points less their centroid; the shape's points have centroid 0.
void solveView(const Shape3d& shape, const Points2& centred, double weight_prior, View& view, int iterations)
{
    const int K = int(shape.modes.size());
    if (view.weights.size() != K)
        view.weights = Eigen::VectorXd::Zero(K);
    for (int it = 0; it < iterations; ++it) {
        const Points3 s = deformed(shape, view.weights);
        const Eigen::Matrix3d sst = s * s.transpose();
        const Mat23 affine = centred * s.transpose() * sst.inverse();
        nearestCamera(affine, view.scale, view.rotation);
        if (K == 0)
            break;
        // x - s R S0 = sum_k w_k s R B_k, with a ridge: the weights stay small unless the
        // points need them.
        const Mat23 camera = view.scale * view.rotation.topRows<2>();
        const Points2 residual = centred - camera * shape.mean;
        Eigen::MatrixXd a(2 * centred.cols(), K);
        for (int k = 0; k < K; ++k) {
            const Points2 column = camera * shape.modes[std::size_t(k)];
            a.col(k) = Eigen::Map<const Eigen::VectorXd>(column.data(), column.size());
        }
        const Eigen::VectorXd r = Eigen::Map<const Eigen::VectorXd>(residual.data(), residual.size());
        const Eigen::MatrixXd normal =
            a.transpose() * a + weight_prior * view.scale * view.scale * Eigen::MatrixXd::Identity(K, K);
        view.weights = normal.ldlt().solve(a.transpose() * r);
    }
}

double viewError(const Shape3d& shape, const Points2& centred, const View& view)
{
    const Points2 p = view.scale * view.rotation.topRows<2>() * deformed(shape, view.weights);
    return std::sqrt((p - centred).colwise().squaredNorm().mean());
}

// The reprojection error over every frame and point.
double overallError(const Shape3d& shape, const std::vector<Points2>& centred, const std::vector<View>& views)
{
    double sum = 0;
    for (std::size_t f = 0; f < centred.size(); ++f)
        sum += std::pow(viewError(shape, centred[f], views[f]), 2);
    return std::sqrt(sum / double(centred.size()));
}

// Rigid factorization with the metric upgrade (docs/pose3d.md): W = M S up to Q, then Q from
// the orthogonality of each frame's two rows.
Points3 rigidShape(const Eigen::MatrixXd& w, double& depth_condition)
{
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(w, Eigen::ComputeThinU | Eigen::ComputeThinV);
    const Eigen::VectorXd sigma = svd.singularValues();
    if (sigma.size() < 3 || !(sigma[2] > 1e-9 * sigma[0]))
        fail("the frames' points do not span three dimensions: every frame shows the same view");
    depth_condition = sigma[2] / sigma[0];
    const Eigen::Vector3d root = sigma.head<3>().cwiseSqrt();
    const Eigen::MatrixXd m = svd.matrixU().leftCols<3>() * root.asDiagonal();
    const Eigen::MatrixXd s = root.asDiagonal() * svd.matrixV().leftCols<3>().transpose();
    const int frames = int(w.rows() / 2);
    // G = Q Q^T, symmetric: g = (g00, g01, g02, g11, g12, g22).
    auto row = [](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
        Eigen::Matrix<double, 1, 6> r;
        r << a[0] * b[0], a[0] * b[1] + a[1] * b[0], a[0] * b[2] + a[2] * b[0], a[1] * b[1], a[1] * b[2] + a[2] * b[1],
            a[2] * b[2];
        return r;
    };
    Eigen::MatrixXd a(2 * frames + 1, 6);
    Eigen::VectorXd b = Eigen::VectorXd::Zero(2 * frames + 1);
    Eigen::Matrix<double, 1, 6> scale_row = Eigen::Matrix<double, 1, 6>::Zero();
    for (int f = 0; f < frames; ++f) {
        const Eigen::Vector3d m1 = m.row(2 * f).transpose(), m2 = m.row(2 * f + 1).transpose();
        a.row(2 * f) = row(m1, m1) - row(m2, m2);
        a.row(2 * f + 1) = row(m1, m2);
        scale_row += (row(m1, m1) + row(m2, m2)) / (2.0 * frames);
    }
    a.row(2 * frames) = scale_row * std::sqrt(double(frames));
    b[2 * frames] = std::sqrt(double(frames));  // the mean camera scale is 1
    const Eigen::Matrix<double, 6, 1> g = a.colPivHouseholderQr().solve(b);
    Eigen::Matrix3d gm;
    gm << g[0], g[1], g[2], g[1], g[3], g[4], g[2], g[4], g[5];
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(gm);
    Eigen::Vector3d lambda = eig.eigenvalues();
    const double top = lambda.maxCoeff();
    if (!(top > 0))
        fail("the frames' points give no metric shape (the views are inconsistent)");
    for (int i = 0; i < 3; ++i)
        lambda[i] = std::max(lambda[i], 1e-6 * top);
    const Eigen::Matrix3d q = eig.eigenvectors() * lambda.cwiseSqrt().asDiagonal();
    return q.inverse() * s;
}

// The non-rigid part: the modes and each frame's weights and camera, alternately.
// A face is left-right symmetric: the mean made so (each point averaged with its partner's
// mirror image across x = 0), in the face's own frame. The modes keep what is not symmetric.
void symmetrise(Shape3d& shape)
{
    const Points3 m = shape.mean;
    for (const auto& [i, j] : shape.mirror)
        shape.mean.col(i) = 0.5 * (m.col(i) + Eigen::Vector3d(-m(0, j), m(1, j), m(2, j)));
}

void refineShapes(const std::vector<Points2>& centred, Shape3d& shape, std::vector<View>& views,
                  const RecoveryOptions& options, bool symmetric = false)
{
    const int F = int(centred.size()), n = shape.pointCount(), K = options.modes;
    const int unknowns = 3 * (K + 1);
    for (int round = 0; round < options.rounds; ++round) {
        // Each point's mean and mode positions from every frame: linear in them, with the same
        // normal matrix for every point (the frames' cameras and weights), so one solve.
        Eigen::MatrixXd normal = Eigen::MatrixXd::Zero(unknowns, unknowns);
        Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(unknowns, n);
        Eigen::MatrixXd design(2, unknowns);
        for (int f = 0; f < F; ++f) {
            const View& v = views[std::size_t(f)];
            const Mat23 camera = v.scale * v.rotation.topRows<2>();
            for (int k = 0; k <= K; ++k)
                design.middleCols(3 * k, 3) = (k == 0 ? 1.0 : v.weights[k - 1]) * camera;
            normal.noalias() += design.transpose() * design;
            rhs.noalias() += design.transpose() * centred[std::size_t(f)];
        }
        // A whisper of ridge: a mode no frame moves stays where it is instead of drifting.
        normal.diagonal().array() += 1e-9 * normal.diagonal().maxCoeff();
        const Eigen::MatrixXd u = normal.ldlt().solve(rhs);
        for (int j = 0; j < n; ++j) {
            shape.mean.col(j) = u.col(j).head<3>();
            for (int k = 0; k < K; ++k)
                shape.modes[std::size_t(k)].col(j) = u.col(j).segment<3>(3 * (k + 1));
        }
        // Centroids to 0 (the translation carries them); the modes orthonormal again, by a PCA
        // of the deformations they make (the weights follow).
        shape.mean.colwise() -= shape.mean.rowwise().mean();
        if (symmetric)
            symmetrise(shape);
        if (K > 0) {
            Eigen::MatrixXd deformations(3 * n, F);
            for (int f = 0; f < F; ++f) {
                Points3 d = Points3::Zero(3, n);
                for (int k = 0; k < K; ++k)
                    d += views[std::size_t(f)].weights[k] * shape.modes[std::size_t(k)];
                d.colwise() -= d.rowwise().mean();
                deformations.col(f) = Eigen::Map<const Eigen::VectorXd>(d.data(), d.size());
            }
            Eigen::JacobiSVD<Eigen::MatrixXd> svd(deformations, Eigen::ComputeThinU | Eigen::ComputeThinV);
            for (int k = 0; k < K; ++k) {
                shape.modes[std::size_t(k)] = Eigen::Map<const Points3>(svd.matrixU().col(k).data(), 3, n);
                for (int f = 0; f < F; ++f)
                    views[std::size_t(f)].weights[k] = svd.singularValues()[k] * svd.matrixV()(f, k);
            }
        }
        for (int f = 0; f < F; ++f)
            solveView(shape, centred[std::size_t(f)], options.weight_prior, views[std::size_t(f)], 2);
        if (options.progress)
            options.progress(symmetric ? "3D shape, symmetric mean" : "3D shape", round + 1, options.rounds);
    }
}

// Puts the shape in the face's own frame: x the normal of the left-right symmetry plane
// (towards the image's right as the frames see it), y the frames' mean image-down direction
// within the plane, z = x cross y (away from the camera); the nose forward (z < 0).
void toFaceFrame(Shape3d& shape, std::vector<View>& views)
{
    Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();
    for (const auto& [i, j] : shape.mirror) {
        const Eigen::Vector3d d = shape.mean.col(i) - shape.mean.col(j);
        scatter += d * d.transpose();
        centre += 0.5 * (shape.mean.col(i) + shape.mean.col(j));
    }
    centre /= double(std::max<std::size_t>(shape.mirror.size(), 1));
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(scatter);
    Eigen::Vector3d x = eig.eigenvectors().col(2);
    Eigen::Vector3d image_x = Eigen::Vector3d::Zero(), image_y = Eigen::Vector3d::Zero();
    for (const View& v : views)
        image_x += v.rotation.row(0).transpose(), image_y += v.rotation.row(1).transpose();
    if (x.dot(image_x) < 0)
        x = -x;
    Eigen::Vector3d y = image_y - image_y.dot(x) * x;
    if (!(y.norm() > 1e-9))
        y = Eigen::Vector3d::UnitY() - x.y() * x;
    y.normalize();
    const Eigen::Vector3d z = x.cross(y);
    Eigen::Matrix3d to_face;
    to_face.row(0) = x.transpose(), to_face.row(1) = y.transpose(), to_face.row(2) = z.transpose();
    shape.mean = to_face * (shape.mean.colwise() - centre);
    for (Points3& m : shape.modes)
        m = to_face * m;
    for (View& v : views) {
        v.rotation = v.rotation * to_face.transpose();
        v.rotation.row(2) = v.rotation.row(0).cross(v.rotation.row(1));
    }
    // Weak perspective cannot tell a face from its depth-reversed twin; a face's middle (nose,
    // lips, chin) stands in front of its sides (the jaw's ends, the eyes' outer corners).
    double middle = 0, all = shape.mean.row(2).mean();
    int on_plane = 0;
    for (const auto& [i, j] : shape.mirror)
        if (i == j)
            middle += shape.mean(2, i), ++on_plane;
    if (on_plane > 0 && middle / on_plane > all) {
        shape.mean.row(2) *= -1;
        for (Points3& m : shape.modes)
            m.row(2) *= -1;
        for (View& v : views) {
            v.rotation.col(2) *= -1;
            v.rotation.row(2) = v.rotation.row(0).cross(v.rotation.row(1));
        }
    }
}

// The bas-relief family (docs/pose3d.md, "Depth prior"): under weak perspective a face lambda
// times as deep, turning about 1 / lambda as far, looks almost the same, so views that turn
// little do not pin lambda. The shape's depth (z in the face's own frame, the modes' too) scaled.
void scaleDepth(Shape3d& shape, double lambda)
{
    shape.mean.row(2) *= lambda;
    for (Points3& m : shape.modes)
        m.row(2) *= lambda;
}

// The mean squared reprojection error over every frame and point with the depth scaled by
// lambda; `views` are refitted from where they were (the cameras' rotations follow the depth).
double errorAtDepthScale(const Shape3d& shape, const std::vector<Points2>& centred, std::vector<View>& views,
                         double lambda, double weight_prior)
{
    Shape3d scaled = shape;
    scaleDepth(scaled, lambda);
    double sum = 0;
    for (std::size_t f = 0; f < centred.size(); ++f) {
        solveView(scaled, centred[f], weight_prior, views[f], 2);
        sum += std::pow(viewError(scaled, centred[f], views[f]), 2);
    }
    return sum / double(centred.size());
}

double depthOverWidth(const Points3& mean)
{
    const double width = mean.row(0).maxCoeff() - mean.row(0).minCoeff();
    return width > 0 ? (mean.row(2).maxCoeff() - mean.row(2).minCoeff()) / width : 0;
}

// How many views see the face from distinct directions (yaw and pitch cells of 2 degrees, about
// the turn that moves a nose a tracker's error): a video's neighbouring frames repeat a view, and
// their errors are the model's more than independent noise, so only distinct views are evidence
// about the depth.
int distinctViews(const std::vector<View>& views)
{
    std::set<std::pair<long, long>> cells;
    for (const View& v : views) {
        const Angles a = anglesOf(v.rotation);
        cells.emplace(std::lround(std::floor(a.yaw / 2.0)), std::lround(std::floor(a.pitch / 2.0)));
    }
    return int(cells.size());
}

// The depth prior's cost at depth scale lambda: the views' evidence (the profile log-likelihood
// of the mean squared error, each distinct view one observation) plus a log-normal prior on
// depth / width about a mean face's.
struct DepthCost {
    const Shape3d& shape;
    const std::vector<Points2>& centred;
    const std::vector<View>& views;
    const RecoveryOptions& options;
    double data_ratio;  // depth / width before the prior
    double evidence;    // distinct views / 2
    double operator()(double log_lambda) const
    {
        std::vector<View> refitted = views;
        const double error = errorAtDepthScale(shape, centred, refitted, std::exp(log_lambda), options.weight_prior);
        const double off = (log_lambda + std::log(data_ratio / kMeanFaceDepthRatio)) / kDepthRatioLogSd;
        return evidence * std::log(error) + options.depth_prior * 0.5 * off * off;
    }
};

// The depth scale the prior chooses: a scan of log lambda from below the views' depth and the
// mean face's to above both, then a golden section about the best step.
double chooseDepthScale(const DepthCost& cost)
{
    const double toward_prior = std::log(kMeanFaceDepthRatio / cost.data_ratio);
    const double lo = std::min(0.0, toward_prior) - 0.7, hi = std::max(0.0, toward_prior) + 0.7;
    const int steps = 20;
    const double step = (hi - lo) / steps;
    double best = 0, best_cost = cost(0.0);
    for (int i = 0; i <= steps; ++i) {
        const double u = lo + i * step, c = cost(u);
        if (c < best_cost)
            best = u, best_cost = c;
    }
    const double golden = 0.5 * (std::sqrt(5.0) - 1);
    double a = best - step, b = best + step;
    double x1 = b - golden * (b - a), x2 = a + golden * (b - a), c1 = cost(x1), c2 = cost(x2);
    for (int it = 0; it < 10; ++it) {
        if (c1 < c2)
            b = x2, x2 = x1, c2 = c1, x1 = b - golden * (b - a), c1 = cost(x1);
        else
            a = x1, x1 = x2, c1 = c2, x2 = a + golden * (b - a), c2 = cost(x2);
    }
    const double refined = c1 < c2 ? x1 : x2;
    return std::exp(std::min(c1, c2) < best_cost ? refined : best);
}

// The modes back to unit Frobenius norm after their depth was scaled (the weights follow).
void renormaliseModes(Shape3d& shape, std::vector<View>& views)
{
    for (std::size_t k = 0; k < shape.modes.size(); ++k) {
        const double norm = shape.modes[k].norm();
        if (!(norm > 0))
            continue;
        shape.modes[k] /= norm;
        for (View& v : views)
            v.weights[Eigen::Index(k)] *= norm;
    }
}

// The shape's depth scaled by lambda, the views' cameras and weights refitted to it.
void rescaleDepth(Shape3d& shape, std::vector<View>& views, const std::vector<Points2>& centred, double lambda,
                  double weight_prior)
{
    scaleDepth(shape, lambda);
    for (std::size_t f = 0; f < centred.size(); ++f)
        solveView(shape, centred[f], weight_prior, views[f], 4);
    renormaliseModes(shape, views);
}

// Moves the shape along the bas-relief family to the depth the prior and the views together
// choose (docs/pose3d.md, "Depth prior"). Only the depth moves: the modes and views are not
// settled again (5 more rounds moved the photos' reprojection by 0.01-0.02 px, either way, and
// drifted their face frame: franck's mirrored frames' yaw 0.4 degrees further from opposite).
void applyDepthPrior(Recovery& r, const std::vector<Points2>& centred, const RecoveryOptions& options)
{
    r.data_depth_ratio = depthOverWidth(r.shape.mean);
    r.distinct_views = distinctViews(r.views);
    if (!(options.depth_prior > 0) || !(r.data_depth_ratio > 0))
        return;
    const DepthCost cost{r.shape, centred, r.views, options, r.data_depth_ratio, 0.5 * r.distinct_views};
    r.depth_scale = chooseDepthScale(cost);
    rescaleDepth(r.shape, r.views, centred, r.depth_scale, options.weight_prior);
}

}  // namespace

Points3 Shape3d::shapeFor(const Eigen::VectorXd& weights) const { return deformed(*this, weights); }

std::vector<std::pair<int, int>> ibug68MirrorPairs()
{
    static const int mirror[68] = {16, 15, 14, 13, 12, 11, 10, 9,  8,  7,  6,  5,  4,  3,  2,  1,  0,
                                   26, 25, 24, 23, 22, 21, 20, 19, 18, 17, 27, 28, 29, 30, 35, 34, 33,
                                   32, 31, 45, 44, 43, 42, 47, 46, 39, 38, 37, 36, 41, 40, 54, 53, 52,
                                   51, 50, 49, 48, 59, 58, 57, 56, 55, 64, 63, 62, 61, 60, 67, 66, 65};
    std::vector<std::pair<int, int>> pairs;
    for (int i = 0; i < 68; ++i)
        pairs.emplace_back(i, mirror[i]);
    return pairs;
}

std::vector<std::pair<int, int>> mirrorPairs(const Shape& symmetric_2d)
{
    const Points2 p = asPoints(symmetric_2d);
    const int n = int(p.cols());
    // The project's 68-point scheme is iBUG's (aam build, the videos' marks): its table, which a
    // mean shape that is a little turned or rolled cannot mislead (franck's paired the jaw's
    // first point with itself and an eye corner with the jaw).
    if (n == 68)
        return ibug68MirrorPairs();
    double axis = p.row(0).mean();
    std::vector<int> partner(std::size_t(n), -1);
    // Each point and its partner are each other's mirror images (a point on the axis is its own):
    // the closest such pairs first, every point in one pair, so that the pairing is a swap of
    // the numbering. The axis is then the pairs' mean middle, and the pairing made again.
    for (int pass = 0; pass < 3; ++pass) {
        std::vector<std::tuple<double, int, int>> candidates;
        for (int i = 0; i < n; ++i)
            for (int j = i; j < n; ++j) {
                const double d = std::hypot(2 * axis - p(0, i) - p(0, j), p(1, i) - p(1, j));
                candidates.emplace_back(d, i, j);
            }
        std::sort(candidates.begin(), candidates.end());
        std::fill(partner.begin(), partner.end(), -1);
        for (const auto& [d, i, j] : candidates)
            if (partner[std::size_t(i)] < 0 && partner[std::size_t(j)] < 0)
                partner[std::size_t(i)] = j, partner[std::size_t(j)] = i;
        double middle = 0;
        for (int i = 0; i < n; ++i)
            middle += 0.5 * (p(0, i) + p(0, partner[std::size_t(i)])) / n;
        axis = middle;
    }
    std::vector<std::pair<int, int>> pairs;
    for (int i = 0; i < n; ++i)
        pairs.emplace_back(i, partner[std::size_t(i)]);
    return pairs;
}

Recovery recoverShape3d(const std::vector<Shape>& frames, const std::vector<std::pair<int, int>>& mirror,
                        const RecoveryOptions& options)
{
    if (frames.size() < 3)
        fail("a 3D shape needs at least 3 frames, " + std::to_string(frames.size()) + " given");
    const int n = pointCount(frames[0]);
    if (n < 4)
        fail("a 3D shape needs at least 4 points a frame");
    const int F = int(frames.size());
    std::vector<Points2> centred;
    std::vector<Eigen::Vector2d> translation;
    Eigen::MatrixXd w(2 * F, n);
    for (int f = 0; f < F; ++f) {
        if (pointCount(frames[std::size_t(f)]) != n)
            fail("frame " + std::to_string(f) + " has " + std::to_string(pointCount(frames[std::size_t(f)])) +
                 " points, the first " + std::to_string(n));
        Points2 p = asPoints(frames[std::size_t(f)]);
        if (!p.allFinite())
            fail("frame " + std::to_string(f) + " has a point that is not a number");
        const Eigen::Vector2d t = p.rowwise().mean();
        p.colwise() -= t;
        w.row(2 * f) = p.row(0);
        w.row(2 * f + 1) = p.row(1);
        centred.push_back(p);
        translation.push_back(t);
    }
    Recovery r;
    r.shape.mean = rigidShape(w, r.depth_condition);
    r.shape.mirror = mirror;
    r.views.resize(std::size_t(F));
    for (int f = 0; f < F; ++f)
        solveView(r.shape, centred[std::size_t(f)], options.weight_prior, r.views[std::size_t(f)], 1);
    r.rigid_rms_px = overallError(r.shape, centred, r.views);
    // The modes start from what the rigid shape leaves: each frame's residual brought back into
    // the shape's frame (its in-plane part), then a PCA over the frames.
    const int K = std::max(0, std::min(options.modes, F - 1));
    if (K > 0) {
        Eigen::MatrixXd back(3 * n, F);
        for (int f = 0; f < F; ++f) {
            const View& v = r.views[std::size_t(f)];
            const Points2 residual = centred[std::size_t(f)] - v.scale * v.rotation.topRows<2>() * r.shape.mean;
            const Points3 d = v.rotation.topRows<2>().transpose() * residual / v.scale;
            back.col(f) = Eigen::Map<const Eigen::VectorXd>(d.data(), d.size());
        }
        Eigen::JacobiSVD<Eigen::MatrixXd> svd(back, Eigen::ComputeThinU | Eigen::ComputeThinV);
        for (int k = 0; k < K; ++k)
            r.shape.modes.push_back(Eigen::Map<const Points3>(svd.matrixU().col(k).data(), 3, n));
        for (int f = 0; f < F; ++f) {
            r.views[std::size_t(f)].weights = Eigen::VectorXd(K);
            for (int k = 0; k < K; ++k)
                r.views[std::size_t(f)].weights[k] = svd.singularValues()[k] * svd.matrixV()(f, k);
        }
        RecoveryOptions o = options;
        o.modes = K;
        refineShapes(centred, r.shape, r.views, o);
    }
    if (!mirror.empty()) {
        // In the face's own frame, the mean held symmetric while the modes and views settle:
        // without it, views with little turn leave the symmetry plane (and so yaw 0) loose.
        toFaceFrame(r.shape, r.views);
        const Shape3d loose = r.shape;
        const std::vector<View> loose_views = r.views;
        const double loose_error = overallError(r.shape, centred, r.views);
        RecoveryOptions o = options;
        o.modes = K;
        refineShapes(centred, r.shape, r.views, o, true);
        toFaceFrame(r.shape, r.views);
        // A symmetric mean that the views cannot take (franck's video: the reprojection went
        // from 0.4 to 6-9 px, the yaw off by tens of degrees; cap12_edit's from 0.19 to 0.54 px, and its
        // mirrored frames then turned the other way within 0.4 degrees, not 22) is not kept.
        // Measured, not understood yet: docs/pose3d.md.
        r.symmetric = overallError(r.shape, centred, r.views) <= std::max(1.5 * loose_error, loose_error + 0.5);
        if (!r.symmetric) {
            r.shape = loose;
            r.views = loose_views;
        }
    }
    if (!mirror.empty())
        applyDepthPrior(r, centred, options);  // the depth is z in the face's own frame
    double total = 0;
    r.shape.mode_sd = Eigen::VectorXd::Zero(K);
    for (int f = 0; f < F; ++f) {
        View& v = r.views[std::size_t(f)];
        v.translation = translation[std::size_t(f)];
        v.rms_px = viewError(r.shape, centred[std::size_t(f)], v);
        total += v.rms_px * v.rms_px;
        for (int k = 0; k < K; ++k)
            r.shape.mode_sd[k] += v.weights[k] * v.weights[k] / F;
    }
    r.shape.mode_sd = r.shape.mode_sd.cwiseSqrt();
    r.rms_px = std::sqrt(total / F);
    return r;
}

std::string depthPriorSummary(const Recovery& r, double strength)
{
    char line[256];
    if (!(r.data_depth_ratio > 0))
        return "depth prior not applied: no left-right point pairs give the face's depth axis";
    if (strength > 0)
        std::snprintf(line, sizeof line,
                      "depth prior %g: the views alone gave %.2f (%d distinct views), scaled by %.2f toward a mean "
                      "face's %.2f",
                      strength, r.data_depth_ratio, r.distinct_views, r.depth_scale, kMeanFaceDepthRatio);
    else
        std::snprintf(line, sizeof line, "depth prior off: the views alone (%d distinct views)", r.distinct_views);
    return line;
}

View fitView(const Shape3d& shape, const Shape& points, double weight_prior)
{
    if (pointCount(points) != shape.pointCount())
        fail("the 3D shape has " + std::to_string(shape.pointCount()) + " points, the frame " +
             std::to_string(pointCount(points)));
    Points2 p = asPoints(points);
    View v;
    v.translation = p.rowwise().mean();
    p.colwise() -= v.translation;
    solveView(shape, p, weight_prior, v, 8);
    v.rms_px = viewError(shape, p, v);
    return v;
}

Shape project(const Shape3d& shape, const View& view)
{
    const Points2 p = (view.scale * view.rotation.topRows<2>() * deformed(shape, view.weights)).colwise() +
                      view.translation;
    Shape s(2 * p.cols());
    for (int k = 0; k < p.cols(); ++k)
        s[2 * k] = p(0, k), s[2 * k + 1] = p(1, k);
    return s;
}

// R = roll * pitch * yaw (docs: the angles' conventions in shape3d.h).
Eigen::Matrix3d rotationOf(const Angles& a)
{
    const double y = a.yaw / kDegrees, p = a.pitch / kDegrees, r = a.roll / kDegrees;
    Eigen::Matrix3d yaw, pitch, roll;
    yaw << std::cos(y), 0, -std::sin(y), 0, 1, 0, std::sin(y), 0, std::cos(y);
    pitch << 1, 0, 0, 0, std::cos(p), -std::sin(p), 0, std::sin(p), std::cos(p);
    roll << std::cos(r), std::sin(r), 0, -std::sin(r), std::cos(r), 0, 0, 0, 1;
    return roll * pitch * yaw;
}

Shape mirrored(const Shape& points, const std::vector<std::pair<int, int>>& mirror)
{
    Shape m(points.size());
    for (const auto& [i, j] : mirror) {
        m[2 * std::size_t(j)] = -points[2 * std::size_t(i)];
        m[2 * std::size_t(j) + 1] = points[2 * std::size_t(i) + 1];
    }
    return m;
}

MirrorCheck mirrorCheck(const Shape3d& shape, const Shape& points)
{
    return mirrorCheck(shape, points, fitView(shape, points));
}

MirrorCheck mirrorCheck(const Shape3d& shape, const Shape& points, const View& view)
{
    const Angles a = anglesOf(view.rotation);
    const Angles b = anglesOf(fitView(shape, mirrored(points, shape.mirror)).rotation);
    return {std::fabs(a.yaw + b.yaw), std::fabs(a.roll + b.roll)};
}

MirrorCheck mirrorCheck(const Shape3d& shape, const std::vector<Shape>& frames)
{
    MirrorCheck sum;
    for (const Shape& f : frames) {
        const MirrorCheck c = mirrorCheck(shape, f);
        sum.yaw_deg += c.yaw_deg / double(frames.size());
        sum.roll_deg += c.roll_deg / double(frames.size());
    }
    return sum;
}

Angles anglesOf(const Eigen::Matrix3d& rotation)
{
    Angles a;
    a.pitch = std::asin(std::clamp(rotation(2, 1), -1.0, 1.0)) * kDegrees;
    a.yaw = std::atan2(rotation(2, 0), rotation(2, 2)) * kDegrees;
    a.roll = std::atan2(rotation(0, 1), rotation(1, 1)) * kDegrees;
    return a;
}

}  // namespace aam::pose3d

