// The float (full-precision) Active Appearance Model the trainer makes, and synthesis from the
// appearance parameters c. See docs/model.md for the meaning of every field and the file format.
//
// Coordinates: the shape model lives in the reference frame, in pixels: Procrustes-aligned
// shapes scaled so that the mean shape is `face_width` pixels wide and placed inside a
// width x height frame. A sample point is fixed in barycentric terms of one mesh triangle.
// Textures are photometrically normalised (zero mean, unit variance against the mean texture);
// colour textures interleave R, G, B per sample point.
#pragma once

#include "landmarks.h"
#include "shape3d_model.h"

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace aam {

using Vec = Eigen::VectorXd;
using Mat = Eigen::MatrixXd;

using Triangle = std::array<int, 3>;

enum class Sampling { Dense, Subdivide };

// One texture sample: barycentric weights in a base mesh triangle, and where it sits in the
// reference frame (integer pixel for dense sampling, anywhere for subdivision).
struct SamplePoint {
    int triangle = 0;
    double w0 = 0, w1 = 0, w2 = 0;
    double x = 0, y = 0;
};

struct ReferenceFrame {
    int width = 0, height = 0;        // pixels
    Shape mean_shape;                 // 2n, reference-frame pixels: the Procrustes mean, which
                                      // photos are aligned to and textures are sampled on
    std::vector<Triangle> triangles;  // the mesh over the landmarks
    Sampling sampling = Sampling::Dense;
    int subdivisions = 0;             // rounds of midpoint subdivision (Subdivide only)
    std::vector<SamplePoint> samples;
    // Subdivide only: the subdivided mesh as triangles over sample indices; the texture between
    // sample points is interpolated linearly over these.
    std::vector<Triangle> sample_triangles;
};

// x ~= mean + basis * b, basis columns orthonormal, variances = eigenvalues of kept modes.
struct LinearModel {
    Vec mean;
    Mat basis;
    Vec variances;       // kept modes
    Vec all_variances;   // every mode PCA found, for the report's cumulative variance
    int modes() const { return int(basis.cols()); }
};

struct NamedParams {
    std::string name;
    Vec c;
};

struct AamModel {
    static constexpr int kFormatVersion = 1;

    int channels = 1;  // 1 grey, 3 RGB
    ReferenceFrame frame;
    Vec point_weights;          // Procrustes weights, one per landmark
    LinearModel shape;          // reference-frame pixels
    LinearModel texture;        // normalised grey levels
    double shape_weight = 1.0;  // r in W_s = r I
    LinearModel appearance;     // b = [r b_s ; b_g] = Q c; mean is zero
    // Photometric de-normalisation for synthesis: g_image = alpha * g + beta (grey levels 0..255),
    // the training set's mean alpha and beta.
    double alpha = 1.0, beta = 0.0;
    std::vector<NamedParams> training_params;  // c of every training photo, by file stem
    std::vector<NamedParams> expressions;      // named c vectors (aam expression add)
    Shape3dModel shape3d;                      // the 3D shape (aam train --3d); empty without

    int pointCount() const { return int(frame.mean_shape.size() / 2); }
    int sampleCount() const { return int(frame.samples.size()); }
    int appearanceModes() const { return appearance.modes(); }

    // The folded linear maps of synthesis: x = shape.mean + shapeFromC() c,
    // g = texture.mean + textureFromC() c (with Q_s the first rows of Q, Q_g the rest).
    Mat shapeFromC() const;    // P_s W_s^-1 Q_s
    Mat textureFromC() const;  // P_g Q_g
    Vec shapeFor(const Vec& c) const;
    Vec textureFor(const Vec& c) const;  // normalised
    Vec appearanceSd() const;            // sqrt of appearance variances
};

// Full-precision model files (binary, versioned, CRC-checked; docs/model.md).
void saveModel(const std::string& path, const AamModel& model);  // atomic
AamModel loadModel(const std::string& path);                      // throws aam::Error naming the file
AamModel parseModel(const std::vector<std::uint8_t>& bytes, const std::string& path);

}  // namespace aam
