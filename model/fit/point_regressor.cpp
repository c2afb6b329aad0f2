#include "point_regressor.h"

#include "error.h"
#include "pca.h"
#include "procrustes.h"
#include "sampling.h"

#include <Eigen/Cholesky>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>

namespace aam::fit {

namespace {

int featuresPerPoint(int half_grid, bool gradients)
{
    const int side = 2 * half_grid + 1;
    return gradients ? 2 * side * side : side * side;
}

// The features of `shape` in `grey`: for each point, a grid of samples around it laid out in
// the frame (so that they turn and scale with the face), each point's samples brought to zero
// mean and unit length (so that lighting does not count). `to_frame` maps the photo to the frame.
void readFeatures(const cv::Mat& grey, const Shape& shape, const Similarity& to_frame, int half_grid,
                  double spacing, bool gradients, float* out)
{
    const Similarity to_photo = inverseSimilarity(to_frame);
    const Shape in_frame = applySimilarity(to_frame, shape);
    const int n = pointCount(shape), side = 2 * half_grid + 1, count = featuresPerPoint(half_grid, gradients);
    // With gradients, one more sample each side for the central differences.
    const int grid = gradients ? side + 2 : side, reach = gradients ? half_grid + 1 : half_grid;
    std::vector<float> values(std::size_t(grid * grid));
    for (int k = 0; k < n; ++k) {
        float* f = out + std::size_t(k) * std::size_t(count);
        for (int v = 0; v < grid; ++v)
            for (int u = 0; u < grid; ++u) {
                const double qx = in_frame[2 * k] + spacing * (u - reach);
                const double qy = in_frame[2 * k + 1] + spacing * (v - reach);
                const double px = to_photo.a * qx - to_photo.b * qy + to_photo.tx;
                const double py = to_photo.b * qx + to_photo.a * qy + to_photo.ty;
                double value;
                sampleBilinear(grey, px, py, &value);
                values[std::size_t(v * grid + u)] = float(value);
            }
        if (gradients) {
            for (int v = 0; v < side; ++v)
                for (int u = 0; u < side; ++u) {
                    const auto at = [&](int du, int dv) { return values[std::size_t((v + 1 + dv) * grid + u + 1 + du)]; };
                    f[2 * (v * side + u)] = at(1, 0) - at(-1, 0);
                    f[2 * (v * side + u) + 1] = at(0, 1) - at(0, -1);
                }
        } else {
            std::copy(values.begin(), values.end(), f);
        }
        // Values lose their mean (the lighting's level); gradients have none to lose.
        float mean = 0;
        if (!gradients) {
            for (int i = 0; i < count; ++i)
                mean += f[i];
            mean /= float(count);
        }
        float energy = 0;
        for (int i = 0; i < count; ++i) {
            f[i] -= mean;
            energy += f[i] * f[i];
        }
        const float scale = 1.0f / std::sqrt(energy + 1e-3f * float(count));
        for (int i = 0; i < count; ++i)
            f[i] *= scale;
    }
}

Similarity toFrame(const Shape& shape, const Shape& frame)
{
    return alignSimilarity(shape, frame, Eigen::VectorXd::Ones(pointCount(shape)));
}

// One training start, in the frame: `from` moved along the marks' own modes, point by point, and
// by a small similarity about the frame's centre.
Shape perturbedStart(const Shape& from, const Eigen::MatrixXd& modes, const Eigen::VectorXd& sd,
                     const PointRegressorOptions& o, std::mt19937& random)
{
    std::normal_distribution<double> normal(0.0, 1.0);
    Shape s = from;
    for (int m = 0; m < modes.cols(); ++m)
        s += modes.col(m) * (o.start_mode_sd * sd[m] * normal(random));
    for (int i = 0; i < s.size(); ++i)
        s[i] += o.start_point_px * normal(random);
    const double angle = o.start_rotation * normal(random), scale = 1 + o.start_scale * normal(random);
    Similarity move;
    move.a = scale * std::cos(angle);
    move.b = scale * std::sin(angle);
    move.tx = o.start_shift_px * normal(random);  // the frame is centred: it turns about the face's centre
    move.ty = o.start_shift_px * normal(random);
    return applySimilarity(move, s);
}

}  // namespace

PointRegressor trainPointRegressor(const std::vector<cv::Mat>& greys, const std::vector<Shape>& marks,
                                   const PointRegressorOptions& o)
{
    if (greys.size() != marks.size() || marks.size() < 2)
        fail("a point regressor needs at least two marked photos, each with its image (got " +
             std::to_string(marks.size()) + " shapes, " + std::to_string(greys.size()) + " images)");
    const int n = pointCount(marks.front());
    for (std::size_t i = 0; i < marks.size(); ++i) {
        if (pointCount(marks[i]) != n)
            fail("a point regressor needs shapes of one point count");
        if (greys[i].type() != CV_8UC1 || greys[i].empty())
            fail("a point regressor reads grey 8-bit images");
    }
    PointRegressor r;
    r.half_grid = o.half_grid;
    // The frame: the marks' Procrustes mean at their mean size, so a frame pixel is about a photo pixel.
    const ProcrustesResult gpa = generalisedProcrustes(marks);
    double size = 0;
    for (const Shape& s : marks)
        size += rmsRadius(s);
    r.frame = gpa.mean * (size / double(marks.size()) / rmsRadius(gpa.mean));

    // The marks' own variation in the frame: the directions training starts are moved along.
    std::vector<Shape> in_frame;
    std::vector<Similarity> mark_to_frame;
    Mat columns(2 * n, Eigen::Index(marks.size()));
    for (std::size_t i = 0; i < marks.size(); ++i) {
        mark_to_frame.push_back(toFrame(marks[i], r.frame));
        in_frame.push_back(applySimilarity(mark_to_frame.back(), marks[i]));
        columns.col(Eigen::Index(i)) = in_frame.back();
    }
    const LinearModel variation = pcaOfColumns(columns);
    const Eigen::MatrixXd& modes = variation.basis;
    const Eigen::VectorXd sd = variation.variances.cwiseSqrt();

    std::mt19937 random(o.seed);
    std::vector<Shape> current;
    std::vector<int> photo_of;
    for (std::size_t i = 0; i < marks.size(); ++i) {
        const Similarity back = inverseSimilarity(mark_to_frame[i]);
        for (int j = 0; j < o.starts_per_photo; ++j) {
            current.push_back(applySimilarity(back, perturbedStart(in_frame[i], modes, sd, o, random)));
            photo_of.push_back(int(i));
        }
    }
    const Eigen::Index samples = Eigen::Index(current.size());
    r.gradients = o.gradients;
    const Eigen::Index features = Eigen::Index(n) * featuresPerPoint(o.half_grid, o.gradients);
    Eigen::MatrixXf x(samples, features), y(samples, 2 * n);
    std::vector<Similarity> to_frame(current.size());
    Eigen::RowVectorXf row(features);  // one start's features (x is column-major)
    for (double spacing : o.spacing) {
        // Each start's features and the move that takes it to its marks, in the frame.
        for (Eigen::Index i = 0; i < samples; ++i) {
            const int p = photo_of[std::size_t(i)];
            to_frame[std::size_t(i)] = toFrame(current[std::size_t(i)], r.frame);
            readFeatures(greys[std::size_t(p)], current[std::size_t(i)], to_frame[std::size_t(i)], o.half_grid, spacing,
                         o.gradients, row.data());
            x.row(i) = row;
            y.row(i) = (applySimilarity(to_frame[std::size_t(i)], marks[std::size_t(p)]) -
                        applySimilarity(to_frame[std::size_t(i)], current[std::size_t(i)]))
                           .cast<float>()
                           .transpose();
        }
        PointRegressor::Stage stage;
        stage.spacing = spacing;
        stage.feature_mean = x.colwise().mean();
        stage.move_mean = y.colwise().mean();
        const Eigen::MatrixXf xc = x.rowwise() - stage.feature_mean;
        const Eigen::MatrixXf yc = y.rowwise() - stage.move_mean;
        if (int(r.stages.size()) < o.local_from) {
            // Ridge regression in its dual form: fewer starts than features.
            Eigen::MatrixXf gram = xc * xc.transpose();
            const float lambda = float(o.ridge) * gram.trace() / float(samples);
            gram.diagonal().array() += lambda;
            stage.weights = xc.transpose() * gram.ldlt().solve(yc);
        } else {
            // Each point's move from its own samples alone: few weights, learnable from few photos.
            const int per = featuresPerPoint(o.half_grid, o.gradients);
            stage.weights = Eigen::MatrixXf::Zero(features, 2 * n);
            for (int k = 0; k < n; ++k) {
                const auto xk = xc.middleCols(Eigen::Index(k) * per, per);
                Eigen::MatrixXf normal = xk.transpose() * xk;
                const float lambda = float(o.local_ridge) * normal.trace() / float(per);
                normal.diagonal().array() += lambda;
                stage.weights.block(Eigen::Index(k) * per, 2 * k, per, 2) =
                    normal.ldlt().solve(xk.transpose() * yc.middleCols(2 * k, 2));
            }
        }
        // The starts move as the stage moves them: the next stage learns from where they land.
        const Eigen::MatrixXf moves = (xc * stage.weights).rowwise() + stage.move_mean;
        for (Eigen::Index i = 0; i < samples; ++i) {
            const Similarity& t = to_frame[std::size_t(i)];
            const Shape moved = applySimilarity(t, current[std::size_t(i)]) + moves.row(i).transpose().cast<double>();
            current[std::size_t(i)] = applySimilarity(inverseSimilarity(t), moved);
        }
        r.stages.push_back(std::move(stage));
    }
    return r;
}

Shape applyPointRegressor(const PointRegressor& r, const cv::Mat& grey, const Shape& start)
{
    if (pointCount(start) != r.pointCount())
        fail("the point regressor has " + std::to_string(r.pointCount()) + " points, the shape " +
             std::to_string(pointCount(start)));
    if (grey.type() != CV_8UC1 || grey.empty())
        fail("the point regressor reads grey 8-bit images");
    Eigen::RowVectorXf features(Eigen::Index(r.pointCount()) * featuresPerPoint(r.half_grid, r.gradients));
    Shape s = start;
    for (const PointRegressor::Stage& stage : r.stages) {
        const Similarity t = toFrame(s, r.frame);
        readFeatures(grey, s, t, r.half_grid, stage.spacing, r.gradients, features.data());
        const Eigen::RowVectorXf move = (features - stage.feature_mean) * stage.weights + stage.move_mean;
        s = applySimilarity(inverseSimilarity(t), applySimilarity(t, s) + move.transpose().cast<double>());
    }
    return s;
}

}  // namespace aam::fit
