#include "expression_apart.h"

#include "error.h"
#include "model3d.h"

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>

namespace aam::pose3d {

namespace {

Eigen::Vector3d asVector(const Angles& a)
{
    return {a.yaw, a.pitch, a.roll};
}

}  // namespace

Angles referenceAngles(const AamModel& model)
{
    return anglesOf(model.shape3d.reference_rotation);
}

CByAngles fitCByAngles(const AamModel& model, const std::vector<Shape>& points)
{
    std::vector<Vec> c;
    for (const NamedParams& p : model.training_params)
        c.push_back(p.c);
    return fitCByAngles(model, c, points);
}

CByAngles fitCByAngles(const AamModel& model, const std::vector<Vec>& seen_c, const std::vector<Shape>& points)
{
    if (model.shape3d.empty())
        fail("c by the head's angles needs the model's 3D shape");
    const std::size_t n = seen_c.size();
    if (points.size() != n)
        fail("c by the head's angles: " + std::to_string(points.size()) + " sets of points for " + std::to_string(n) +
             " frames");
    const Eigen::Index m = model.appearance.modes();
    Eigen::MatrixXd angles(Eigen::Index(n), 3), c(Eigen::Index(n), m);
    for (std::size_t i = 0; i < n; ++i) {
        const std::optional<Angles> seen = headAngles(model, points[i]);
        if (!seen || seen_c[i].size() != m)
            fail("c by the head's angles: frame " + std::to_string(i) + " has not the model's point or mode count");
        angles.row(Eigen::Index(i)) = asVector(*seen).transpose();
        c.row(Eigen::Index(i)) = seen_c[i].transpose();
    }
    CByAngles out;
    out.frames = int(n);
    out.per_degree = Eigen::MatrixXd::Zero(m, 3);
    const Eigen::MatrixXd da = angles.rowwise() - angles.colwise().mean();
    const Eigen::MatrixXd dc = c.rowwise() - c.colwise().mean();
    const Eigen::Vector3d sd = (da.colwise().squaredNorm() / double(std::max<std::size_t>(n, 1))).cwiseSqrt().transpose();
    out.spread = {sd[0], sd[1], sd[2]};
    std::vector<Eigen::Index> used;
    for (Eigen::Index k = 0; k < 3; ++k)
        if (sd[k] >= kMinAngleSpreadDeg)
            used.push_back(k);
    // Fewer frames than slopes plus one say nothing about them.
    if (used.empty() || n < used.size() + 2)
        return out;
    Eigen::MatrixXd x(Eigen::Index(n), Eigen::Index(used.size()));
    for (std::size_t k = 0; k < used.size(); ++k)
        x.col(Eigen::Index(k)) = da.col(used[k]);
    const Eigen::MatrixXd slopes = x.colPivHouseholderQr().solve(dc);  // used x m
    for (std::size_t k = 0; k < used.size(); ++k)
        out.per_degree.col(used[k]) = slopes.row(Eigen::Index(k)).transpose();
    const double total = dc.squaredNorm();
    out.explained = total > 0 ? 1 - (dc - x * slopes).squaredNorm() / total : 0;
    return out;
}

std::string describe(const CByAngles& fit)
{
    char line[256];
    std::snprintf(line, sizeof line,
                  "the expression apart from the pose: the head's angles explain %.0f%% of c's variance over %d "
                  "frames (their sd: yaw %.1f, pitch %.1f, roll %.1f degrees%s)",
                  100 * fit.explained, fit.frames, fit.spread.yaw, fit.spread.pitch, fit.spread.roll,
                  fit.per_degree.isZero() ? "; too little turn to learn from, c kept as seen" : "");
    return line;
}

Vec expressionOf(const AamModel& model, const Vec& c, const Angles& seen)
{
    const Eigen::Vector3d turn = asVector(seen) - asVector(referenceAngles(model));
    return c - model.shape3d.c_per_degree * turn;
}

}  // namespace aam::pose3d
