#include "projection.h"

#include "error.h"
#include "triangle_raster.h"
#include "float_renderer.h"
#include "texture.h"

#include <algorithm>
#include <cmath>

namespace aam {

double psnrFromRms(double rms)
{
    return rms > 0 ? 20.0 * std::log10(255.0 / rms) : 99.0;
}

namespace {

void checkFace(const AamModel& model, const cv::Mat& photo, const Shape& points)
{
    if (pointCount(points) != model.pointCount())
        fail("the model has " + std::to_string(model.pointCount()) + " points, the photo's landmarks " +
             std::to_string(pointCount(points)));
    if (photo.channels() != model.channels)
        fail("the photo has " + std::to_string(photo.channels()) + " channels, the model " +
             std::to_string(model.channels));
}

}  // namespace

FaceParams paramsOf(const AamModel& model, const cv::Mat& photo, const Shape& points, bool uncorrelated_as_mean)
{
    checkFace(model, photo, points);
    FaceParams p;
    // Shape parameters: align to the shape training aligned to (the Procrustes mean in the
    // reference frame), then project onto the shape modes.
    p.to_frame = alignSimilarity(points, model.frame.mean_shape, model.point_weights);
    p.b_shape = model.shape.basis.transpose() * (applySimilarity(p.to_frame, points) - model.shape.mean);
    // Texture parameters: sample through the mesh, normalise against the mean texture.
    p.raw_texture = sampleTexture(photo, points, model.frame);
    const Vec& raw = p.raw_texture;
    Vec g;
    const double beta = raw.mean();
    const double alpha = (raw.array() - beta).matrix().dot(model.texture.mean) / double(raw.size());
    if (uncorrelated_as_mean && !(std::fabs(alpha) > 1e-9)) {
        p.alpha = alpha;
        p.beta = beta;
        g = model.texture.mean;
    } else {
        const Photometric photometric = normaliseTexture(raw, model.texture.mean, g);
        p.alpha = photometric.alpha;
        p.beta = photometric.beta;
    }
    p.b_texture = model.texture.basis.transpose() * (g - model.texture.mean);
    // Appearance parameters.
    Vec b(p.b_shape.size() + p.b_texture.size());
    b << model.shape_weight * p.b_shape, p.b_texture;
    p.c = model.appearance.basis.transpose() * b;
    return p;
}

ChannelLight lightOf(const AamModel& model, const FaceParams& params, double clamp_sd)
{
    ChannelLight light;
    const Vec sd = model.appearanceSd();
    if (params.c.size() != sd.size() || params.raw_texture.size() != Eigen::Index(model.sampleCount()) * model.channels)
        return light;
    const Vec c = params.c.cwiseMax(-clamp_sd * sd).cwiseMin(clamp_sd * sd);
    const Vec rebuilt = (model.alpha * model.textureFor(c)).array() + model.beta;
    const Vec& seen = params.raw_texture;
    const int channels = model.channels;
    for (int ch = 0; ch < channels; ++ch) {
        // Samples the camera clipped say nothing of the light's gain: left out.
        double n = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;
        for (Eigen::Index i = ch; i < seen.size(); i += channels) {
            const double x = rebuilt[i], y = seen[i];
            if (y <= 2 || y >= 253)
                continue;
            n += 1, sx += x, sy += y, sxx += x * x, sxy += x * y;
        }
        const double var = sxx - sx * sx / std::max(n, 1.0);
        if (n < 16 || !(var > 1e-6 * std::max(n, 1.0)))
            continue;  // too few samples, or a flat rebuild: the model's own light
        const double gain = (sxy - sx * sy / n) / var;
        if (!(gain > 1.0 / 16 && gain < 16))
            continue;
        light.gain[ch] = gain;
        // y = gain (x - 128) + 128 + offset, the runtime's form (aamrt::Light).
        light.offset[ch] = (sy - gain * sx) / n - 128.0 * (1.0 - gain);
    }
    for (int ch = channels; ch < 3; ++ch)
        light.gain[ch] = light.gain[0], light.offset[ch] = light.offset[0];
    return light;
}

Projection project(const AamModel& model, const cv::Mat& photo, const Shape& points)
{
    return project(model, photo, points, paramsOf(model, photo, points));
}

Projection project(const AamModel& model, const cv::Mat& photo, const Shape& points, const FaceParams& params)
{
    checkFace(model, photo, points);
    Projection p;
    static_cast<FaceParams&>(p) = params;

    // Rebuild from c alone, back in the photo's coordinates and lighting.
    p.rebuilt_points = applySimilarity(inverseSimilarity(p.to_frame), model.shapeFor(p.c));
    cv::Mat reference = referenceImage(model, model.textureFor(p.c), p.alpha, p.beta);
    p.rebuilt = photo.clone();
    warpReferenceToShape(model, reference, p.rebuilt_points, p.rebuilt);

    double squared = 0;
    for (int k = 0; k < pointCount(points); ++k)
        squared += std::pow(p.rebuilt_points[2 * k] - points[2 * k], 2) +
                   std::pow(p.rebuilt_points[2 * k + 1] - points[2 * k + 1], 2);
    p.shape_rms_px = std::sqrt(squared / pointCount(points));

    // Texture error over the face region the photo's own landmarks cover.
    p.face_mask = cv::Mat(photo.rows, photo.cols, CV_8UC1, cv::Scalar(0));
    const int channels = photo.channels();
    double err = 0;
    long count = 0;
    for (const Triangle& t : model.frame.triangles)
        rasterTriangle(points[2 * t[0]], points[2 * t[0] + 1], points[2 * t[1]], points[2 * t[1] + 1],
                       points[2 * t[2]], points[2 * t[2] + 1], photo.cols, photo.rows,
                       [&](int x, int y, double, double, double) {
                           p.face_mask.at<std::uint8_t>(y, x) = 255;
                           const std::uint8_t* a = photo.ptr<std::uint8_t>(y) + x * channels;
                           const std::uint8_t* r = p.rebuilt.ptr<std::uint8_t>(y) + x * channels;
                           for (int c = 0; c < channels; ++c) {
                               double d = double(a[c]) - double(r[c]);
                               err += d * d;
                               ++count;
                           }
                       });
    p.texture_rms = count ? std::sqrt(err / double(count)) : 0;
    p.psnr_db = psnrFromRms(p.texture_rms);
    return p;
}

cv::Mat sideBySide(const cv::Mat& photo, const cv::Mat& rebuilt)
{
    cv::Mat out;
    cv::hconcat(photo, rebuilt, out);
    return out;
}

}  // namespace aam
