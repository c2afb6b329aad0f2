#include "shape_check.h"

#include "procrustes.h"

#include <cmath>

namespace aam::annotate {

namespace {

Shape centredUnit(const Shape& s)
{
    const int n = pointCount(s);
    double cx = 0, cy = 0;
    for (int k = 0; k < n; ++k) {
        cx += s[2 * k];
        cy += s[2 * k + 1];
    }
    cx /= n;
    cy /= n;
    Shape out(s.size());
    for (int k = 0; k < n; ++k) {
        out[2 * k] = s[2 * k] - cx;
        out[2 * k + 1] = s[2 * k + 1] - cy;
    }
    const double radius = std::sqrt(out.squaredNorm() / n);
    return radius > 0 ? Shape(out / radius) : out;
}

}  // namespace

double procrustesDistance(const Shape& shape, const Shape& mean)
{
    const int n = pointCount(shape);
    if (n < 2 || shape.size() != mean.size() || !shape.allFinite())
        return INFINITY;
    const Shape a = centredUnit(shape), b = centredUnit(mean);
    const Shape aligned = applySimilarity(alignSimilarity(a, b, Eigen::VectorXd::Ones(n)), a);
    return std::sqrt((aligned - b).squaredNorm() / n);
}

}  // namespace aam::annotate
