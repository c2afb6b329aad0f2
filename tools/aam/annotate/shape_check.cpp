#include "shape_check.h"

#include "procrustes.h"

#include <cmath>

namespace aam::annotate {

namespace {

Shape centredUnit(const Shape& s)
{
    const double radius = rmsRadius(s);
    const Shape out = centred(s);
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
