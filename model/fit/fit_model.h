// What fitting needs of a trained model, precomputed once: reference frames at 1/4, 1/2 and full
// size, each with its template (the mean texture), the texture basis, the shape basis with the
// global similarity folded in, the warp Jacobian per pixel and the project-out steepest-descent
// images (Matthews and Baker 2004, "Active Appearance Models Revisited"). docs/fitting.md.
//
// Built from the float model at load (a few tens of milliseconds), not stored by `aam train`:
// a model file of any age fits, and the levels follow any change of this code.
#pragma once

#include "aam_model.h"

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <array>
#include <vector>

namespace aam::fit {

using VecF = Eigen::VectorXf;
using MatF = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic>;
using MatRowF = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// Which values of a colour photo the error image holds.
enum class FitChannels {
    Luminance,  // one value a pixel (ITU-R 601 weights), a third of the work
    All,        // R, G and B: the model's own texture
};

// One reference pixel of a level: where it is and which mesh triangle holds it.
struct LevelPixel {
    int x = 0, y = 0;
    int triangle = 0;
    float w0 = 0, w1 = 0, w2 = 0;  // barycentric weights of the triangle's vertices at the pixel
};

// The pixels of one mesh triangle, consecutive in FitLevel::pixels.
struct TriangleSpan {
    int first = 0, count = 0;
};

struct FitLevel {
    double scale = 1;        // this level's reference frame = the model's, scaled by this
    int width = 0, height = 0;
    int channels = 1;        // values a pixel in the error image
    Shape mesh;              // the model's mean shape scaled: vertices in this level's pixels
    std::vector<LevelPixel> pixels;        // grouped by triangle
    std::vector<TriangleSpan> triangle_pixels;
    // Per triangle: the inverse of the reference edge matrix [v1 - v0, v2 - v0], row-major, for
    // the affine map of a triangle from the reference frame to the photo.
    std::vector<std::array<double, 4>> edge_inverse;

    VecF mean;               // template A0, pixels x channels, zero mean and unit variance
    MatF modes;              // appearance basis, orthonormal, orthogonal to 1 and A0
    MatF projected;          // [1, A0, modes] orthonormalised: what the photometric normalisation
                             // and the appearance take out of the error image
    MatF mean_gradient_x, mean_gradient_y;    // (pixels x channels) x 1
    MatF modes_gradient_x, modes_gradient_y;  // (pixels x channels) x modes
    MatF jacobian_x, jacobian_y;              // (pixels x channels) x parameters: dW/dp at each value
    // Project-out: the steepest-descent images with the appearance and the photometric
    // normalisation taken out (transposed, parameters x values) and their Gauss-Newton Hessian.
    MatRowF project_out_sd_t;
    Eigen::MatrixXd project_out_hessian;
    // The shape prior's precision per parameter: 0 for the similarity (a pose costs nothing),
    // 1 / variance for a shape mode (variances in this level's pixels squared).
    Eigen::VectorXd parameter_precision;
    Eigen::MatrixXd shape_basis;              // 2V x parameters, orthonormal: similarity, modes

    int parameters() const { return int(shape_basis.cols()); }
    int values() const { return int(mean.size()); }
};

struct FitModel {
    const AamModel* model = nullptr;  // must outlive the fit model
    FitChannels fit_channels = FitChannels::Luminance;
    std::vector<FitLevel> levels;     // coarsest first
    // Vertex -> the triangles around it, for composing the piecewise-affine warp.
    std::vector<std::vector<int>> vertex_triangles;
    Vec shape_sd;                     // sd of each shape mode (full-size reference pixels)
    // The mean face in grey levels (luminance), cropped to the mean shape's bounding box: the
    // template automatic initialisation searches the photo for.
    cv::Mat mean_face;  // CV_32FC1

    int pointCount() const { return model->pointCount(); }
};

struct FitModelOptions {
    FitChannels channels = FitChannels::Luminance;  // a grey model always fits its one channel
    int levels = 3;                                 // 1/4, 1/2, full size
};

// The bounding box of a shape's points.
cv::Rect2d boundingBox(const Shape& shape);

// Throws aam::Error when the model cannot be fitted (no shape or texture modes).
FitModel buildFitModel(const AamModel& model, const FitModelOptions& options = {});

}  // namespace aam::fit
