// Weighted Procrustes alignment (Cootes, Taylor, Cooper and Graham 1995).
#pragma once

#include "landmarks.h"

#include <vector>

namespace aam {

// A similarity transform: (x, y) -> (a x - b y + tx, b x + a y + ty), i.e. scale s = |(a, b)|,
// rotation theta = atan2(b, a), translation t.
struct Similarity {
    double a = 1, b = 0, tx = 0, ty = 0;
    double scale() const;
    double rotation() const;
};

Shape applySimilarity(const Similarity& t, const Shape& shape);
Similarity inverseSimilarity(const Similarity& t);

// The similarity that maps `from` onto `to` minimising sum_k w_k |T(from_k) - to_k|^2 (closed form).
Similarity alignSimilarity(const Shape& from, const Shape& to, const Eigen::VectorXd& weights);

// The method's point weights: w_k = 1 / sum_l Var(R_kl), R_kl the distance between points k and l.
// Distances are measured on shapes scaled to unit size first, so that a photo taken closer does
// not count as variation. Normalised to sum to the point count (mean weight 1).
Eigen::VectorXd pointWeights(const std::vector<Shape>& shapes);

struct ProcrustesResult {
    std::vector<Shape> aligned;              // every shape aligned to the mean
    std::vector<Similarity> transforms;      // original -> aligned
    Shape mean;                              // centred at the origin, unit norm
    Eigen::VectorXd weights;
    int iterations = 0;
    double change = 0;                       // last change of the mean (unit-norm units)
    double residual = 0;                     // RMS distance of aligned points to the mean, same units
    bool converged = false;
};

// Generalised Procrustes analysis: align all to one shape, take the mean, normalise its scale and
// orientation, re-align, until the mean moves less than `tolerance` (norm of the change).
ProcrustesResult generalisedProcrustes(const std::vector<Shape>& shapes, double tolerance = 1e-9,
                                       int max_iterations = 200);

}  // namespace aam
