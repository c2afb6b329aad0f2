#include "head_depth.h"

#include "error.h"

#include <Eigen/Dense>

namespace aam::pose3d {

namespace {

// Non-rigid weights are held near their spread: a ridge of this much (in sd units) against
// the data, so that a mode the 3D shape cannot explain does not borrow absurd weights.
constexpr double kModePrior = 0.1;

// The 3D motions a 2D shape change may come from, in reference-camera coordinates, one column
// each (point j's x, y, z at rows 3j..3j+2): the non-rigid modes at +1 sd, a turn about the
// camera's x (pitch), y (yaw) and z (roll) axes through the centroid, a scale, a shift in x, y.
Eigen::MatrixXd motions(const Shape3dModel& s, const Eigen::Matrix3Xd& posed)
{
    const int n = s.pointCount(), k = s.modeCount();
    const Eigen::Vector3d centroid = posed.rowwise().mean();
    Eigen::MatrixXd g = Eigen::MatrixXd::Zero(3 * n, k + 6);
    for (int mode = 0; mode < k; ++mode)
        for (int j = 0; j < n; ++j)
            g.block<3, 1>(3 * j, mode) = s.reference_rotation * s.modes.block<3, 1>(3 * j, mode) * s.mode_sd[mode];
    for (int j = 0; j < n; ++j) {
        const Eigen::Vector3d p = posed.col(j) - centroid;
        g.block<3, 1>(3 * j, k + 0) = Eigen::Vector3d::UnitX().cross(p);
        g.block<3, 1>(3 * j, k + 1) = Eigen::Vector3d::UnitY().cross(p);
        g.block<3, 1>(3 * j, k + 2) = Eigen::Vector3d::UnitZ().cross(p);
        g.block<3, 1>(3 * j, k + 3) = p;
        g(3 * j + 0, k + 4) = 1;
        g(3 * j + 1, k + 5) = 1;
    }
    return g;
}

}  // namespace

HeadDepth headDepth(const AamModel& model)
{
    const Shape3dModel& s = model.shape3d;
    if (s.empty())
        fail("the model has no 3D shape (train it with --3d)");
    const int n = s.pointCount(), k = s.modeCount(), m = model.appearanceModes();
    HeadDepth d;
    d.rotation = s.reference_rotation;
    const Eigen::Matrix3Xd posed = s.reference_rotation * s.mean;
    d.mean = posed.row(2).transpose();
    d.pivot = d.mean.mean();

    const Eigen::MatrixXd g = motions(s, posed);
    Eigen::MatrixXd seen(2 * n, g.cols()), depth(n, g.cols());  // the image rows, the depth rows
    for (int j = 0; j < n; ++j) {
        seen.row(2 * j) = g.row(3 * j);
        seen.row(2 * j + 1) = g.row(3 * j + 1);
        depth.row(j) = g.row(3 * j + 2);
    }
    Eigen::MatrixXd normal = seen.transpose() * seen;
    const double weight = normal.diagonal().head(k).sum() / std::max(1, k);
    for (int mode = 0; mode < k; ++mode)
        normal(mode, mode) += kModePrior * weight;
    normal.diagonal().array() += 1e-9 * normal.diagonal().maxCoeff();
    const Eigen::LDLT<Eigen::MatrixXd> solver(normal);

    const Mat change = model.shapeFromC() * model.appearanceSd().asDiagonal();  // 2n x m, +1 sd
    d.per_sd.resize(n, m);
    double total = 0, left = 0;
    for (int mode = 0; mode < m; ++mode) {
        const Eigen::VectorXd w = solver.solve(seen.transpose() * change.col(mode));
        d.per_sd.col(mode) = depth * w;
        total += change.col(mode).squaredNorm();
        left += (seen * w - change.col(mode)).squaredNorm();
    }
    d.explained = total > 0 ? 1 - left / total : 1;
    return d;
}

}  // namespace aam::pose3d
