#include "procrustes.h"

#include "error.h"

#include <cmath>

namespace aam {

double Similarity::scale() const { return std::hypot(a, b); }
double Similarity::rotation() const { return std::atan2(b, a); }

Shape applySimilarity(const Similarity& t, const Shape& shape)
{
    Shape out(shape.size());
    for (int k = 0; k < pointCount(shape); ++k) {
        double x = shape[2 * k], y = shape[2 * k + 1];
        out[2 * k] = t.a * x - t.b * y + t.tx;
        out[2 * k + 1] = t.b * x + t.a * y + t.ty;
    }
    return out;
}

Similarity inverseSimilarity(const Similarity& t)
{
    double d = t.a * t.a + t.b * t.b;
    Similarity inv;
    inv.a = t.a / d;
    inv.b = -t.b / d;
    inv.tx = -(inv.a * t.tx - inv.b * t.ty);
    inv.ty = -(inv.b * t.tx + inv.a * t.ty);
    return inv;
}

namespace {

void weightedCentroid(const Shape& s, const Eigen::VectorXd& w, double& cx, double& cy)
{
    double sw = 0;
    cx = cy = 0;
    for (int k = 0; k < pointCount(s); ++k) {
        cx += w[k] * s[2 * k];
        cy += w[k] * s[2 * k + 1];
        sw += w[k];
    }
    cx /= sw;
    cy /= sw;
}

Shape translated(const Shape& s, double dx, double dy)
{
    Shape out = s;
    for (int k = 0; k < pointCount(s); ++k) {
        out[2 * k] += dx;
        out[2 * k + 1] += dy;
    }
    return out;
}

}  // namespace

Similarity alignSimilarity(const Shape& from, const Shape& to, const Eigen::VectorXd& weights)
{
    // With both shapes centred on their weighted centroids the weighted least-squares solution is
    // a = sum w (x.x') / sum w |x|^2, b = sum w (x cross x') / sum w |x|^2.
    double fx, fy, gx, gy;
    weightedCentroid(from, weights, fx, fy);
    weightedCentroid(to, weights, gx, gy);
    double sxx = 0, dot = 0, cross = 0;
    for (int k = 0; k < pointCount(from); ++k) {
        double x = from[2 * k] - fx, y = from[2 * k + 1] - fy;
        double u = to[2 * k] - gx, v = to[2 * k + 1] - gy;
        sxx += weights[k] * (x * x + y * y);
        dot += weights[k] * (x * u + y * v);
        cross += weights[k] * (x * v - y * u);
    }
    if (!(sxx > 0))
        fail("cannot align a shape whose points all coincide");
    Similarity t;
    t.a = dot / sxx;
    t.b = cross / sxx;
    t.tx = gx - (t.a * fx - t.b * fy);
    t.ty = gy - (t.b * fx + t.a * fy);
    return t;
}

Eigen::VectorXd pointWeights(const std::vector<Shape>& shapes)
{
    const int n = pointCount(shapes.front());
    const int m = int(shapes.size());
    Eigen::VectorXd uniform = Eigen::VectorXd::Ones(n);
    if (m < 2)
        return uniform;
    // Distances on shapes scaled to unit norm about their centroid.
    Eigen::MatrixXd sum = Eigen::MatrixXd::Zero(n, n), sum_sq = Eigen::MatrixXd::Zero(n, n);
    for (const auto& raw : shapes) {
        double cx, cy;
        weightedCentroid(raw, uniform, cx, cy);
        Shape s = translated(raw, -cx, -cy);
        s /= s.norm();
        for (int k = 0; k < n; ++k)
            for (int l = k + 1; l < n; ++l) {
                double d = std::hypot(s[2 * k] - s[2 * l], s[2 * k + 1] - s[2 * l + 1]);
                sum(k, l) += d;
                sum_sq(k, l) += d * d;
            }
    }
    Eigen::VectorXd w(n);
    for (int k = 0; k < n; ++k) {
        double total_variance = 0;
        for (int l = 0; l < n; ++l) {
            if (l == k)
                continue;
            int i = std::min(k, l), j = std::max(k, l);
            double mean = sum(i, j) / m;
            total_variance += std::max(0.0, sum_sq(i, j) / m - mean * mean);
        }
        w[k] = total_variance > 0 ? 1.0 / total_variance : 0.0;
    }
    if (!(w.sum() > 0))
        return uniform;  // every shape identical: nothing to tell the points apart
    // A point that never moves relative to the others would get an infinite weight; cap it so one
    // point cannot dominate the fit.
    double cap = 100.0 * w.mean();
    for (int k = 0; k < n; ++k)
        if (w[k] == 0 || w[k] > cap)
            w[k] = cap;
    return w * (n / w.sum());
}

ProcrustesResult generalisedProcrustes(const std::vector<Shape>& shapes, double tolerance, int max_iterations)
{
    if (shapes.empty())
        fail("Procrustes alignment needs at least one shape");
    ProcrustesResult r;
    r.weights = pointWeights(shapes);
    const std::size_t m = shapes.size();
    // The first shape, centred and of unit norm, fixes the orientation of the mean.
    double cx, cy;
    weightedCentroid(shapes.front(), r.weights, cx, cy);
    Shape reference = translated(shapes.front(), -cx, -cy);
    reference /= reference.norm();
    Shape mean = reference;
    r.aligned.resize(m);
    r.transforms.resize(m);
    for (r.iterations = 1; r.iterations <= max_iterations; ++r.iterations) {
        Shape sum = Shape::Zero(mean.size());
        for (std::size_t i = 0; i < m; ++i) {
            r.transforms[i] = alignSimilarity(shapes[i], mean, r.weights);
            r.aligned[i] = applySimilarity(r.transforms[i], shapes[i]);
            sum += r.aligned[i];
        }
        // Normalise the new mean: orientation and position of the reference, unit norm.
        Shape next = applySimilarity(alignSimilarity(sum / double(m), reference, r.weights), sum / double(m));
        weightedCentroid(next, r.weights, cx, cy);
        next = translated(next, -cx, -cy);
        next /= next.norm();
        r.change = (next - mean).norm();
        mean = next;
        if (r.change < tolerance) {
            r.converged = true;
            break;
        }
    }
    r.iterations = std::min(r.iterations, max_iterations);
    // Final alignment to the converged mean.
    double squared = 0;
    for (std::size_t i = 0; i < m; ++i) {
        r.transforms[i] = alignSimilarity(shapes[i], mean, r.weights);
        r.aligned[i] = applySimilarity(r.transforms[i], shapes[i]);
        squared += (r.aligned[i] - mean).squaredNorm();
    }
    r.mean = mean;
    r.residual = std::sqrt(squared / double(m * pointCount(mean)));
    return r;
}

}  // namespace aam
