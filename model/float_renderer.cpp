#include "float_renderer.h"

#include "error.h"
#include "triangle_raster.h"
#include "sampling.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace aam {

namespace {

struct Box {
    double minx, miny, maxx, maxy;
};

Box boundingBox(const Shape& s)
{
    Box b{1e300, 1e300, -1e300, -1e300};
    for (int k = 0; k < pointCount(s); ++k) {
        b.minx = std::min(b.minx, s[2 * k]);
        b.maxx = std::max(b.maxx, s[2 * k]);
        b.miny = std::min(b.miny, s[2 * k + 1]);
        b.maxy = std::max(b.maxy, s[2 * k + 1]);
    }
    return b;
}

}  // namespace

Pose defaultPose(const AamModel& model, int width, int height, double margin)
{
    Box b = boundingBox(model.frame.mean_shape);
    double m = margin * std::min(width, height);
    Pose p;
    p.scale = std::min((width - 2 * m) / (b.maxx - b.minx), (height - 2 * m) / (b.maxy - b.miny));
    p.rotation = 0;
    // Pixel centres are integer coordinates: the frame spans -0.5 .. width - 0.5.
    p.tx = (width - 1) / 2.0;
    p.ty = (height - 1) / 2.0;
    return p;
}

PoseAnchor poseAnchor(const AamModel& model)
{
    const Box b = boundingBox(model.frame.mean_shape);
    return {(b.minx + b.maxx) / 2, (b.miny + b.maxy) / 2};
}

Pose poseOfPlacement(const Similarity& placed, const PoseAnchor& anchor)
{
    // The runtime turns (u - anchor) by the rotation r counter-clockwise on screen:
    // x = s cos r du + s sin r dv + tx', so s cos r = a and s sin r = -b.
    Pose pose;
    pose.scale = std::hypot(placed.a, placed.b);
    pose.rotation = std::atan2(-placed.b, placed.a);
    pose.tx = placed.a * anchor.x - placed.b * anchor.y + placed.tx;
    pose.ty = placed.b * anchor.x + placed.a * anchor.y + placed.ty;
    return pose;
}

Shape placeShape(const AamModel& model, const Shape& reference_shape, const Pose& pose)
{
    const PoseAnchor anchor = poseAnchor(model);
    const double ax = anchor.x, ay = anchor.y;
    double ca = pose.scale * std::cos(pose.rotation), sa = pose.scale * std::sin(pose.rotation);
    Shape out(reference_shape.size());
    for (int k = 0; k < pointCount(reference_shape); ++k) {
        double x = reference_shape[2 * k] - ax, y = reference_shape[2 * k + 1] - ay;
        // Counter-clockwise on screen with y pointing down.
        out[2 * k] = ca * x + sa * y + pose.tx;
        out[2 * k + 1] = -sa * x + ca * y + pose.ty;
    }
    return out;
}

std::vector<ReferencePixel> referenceRaster(const AamModel& model)
{
    const ReferenceFrame& f = model.frame;
    const int w = f.width, h = f.height;
    std::vector<int> slot(std::size_t(w) * std::size_t(h), -1);
    std::vector<ReferencePixel> pixels;
    auto add = [&](const ReferencePixel& p) {
        slot[std::size_t(p.y) * std::size_t(w) + std::size_t(p.x)] = int(pixels.size());
        pixels.push_back(p);
    };
    if (f.sampling == Sampling::Dense) {
        for (std::size_t i = 0; i < f.samples.size(); ++i) {
            int x = int(std::lround(f.samples[i].x)), y = int(std::lround(f.samples[i].y));
            if (x < 0 || y < 0 || x >= w || y >= h || slot[std::size_t(y) * std::size_t(w) + std::size_t(x)] >= 0)
                fail("model: dense sample " + std::to_string(i) + " is outside the frame or repeated");
            add({x, y, {int(i), int(i), int(i)}, {1.0, 0.0, 0.0}});
        }
    } else {
        for (const Triangle& t : f.sample_triangles) {
            const SamplePoint &a = f.samples[std::size_t(t[0])], &b = f.samples[std::size_t(t[1])],
                              &c = f.samples[std::size_t(t[2])];
            rasterTriangle(a.x, a.y, b.x, b.y, c.x, c.y, w, h, [&](int x, int y, double w0, double w1, double w2) {
                if (slot[std::size_t(y) * std::size_t(w) + std::size_t(x)] < 0)
                    add({x, y, {t[0], t[1], t[2]}, {w0, w1, w2}});
            });
        }
    }
    // Border fill: rings of pixels just outside, each copying an inside neighbour (the first of
    // the 8-neighbourhood in a fixed order, so the exporter and the renderer agree exactly).
    static const int dx[8] = {-1, 1, 0, 0, -1, 1, -1, 1}, dy[8] = {0, 0, -1, 1, -1, -1, 1, 1};
    for (int ring = 0; ring < kBorderFill; ++ring) {
        std::vector<ReferencePixel> added;
        std::vector<int> ring_slot = slot;
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
                if (slot[std::size_t(y) * std::size_t(w) + std::size_t(x)] >= 0)
                    continue;
                for (int k = 0; k < 8; ++k) {
                    int nx = x + dx[k], ny = y + dy[k];
                    if (nx < 0 || ny < 0 || nx >= w || ny >= h)
                        continue;
                    int from = slot[std::size_t(ny) * std::size_t(w) + std::size_t(nx)];
                    if (from >= 0) {
                        ReferencePixel p = pixels[std::size_t(from)];
                        p.x = x;
                        p.y = y;
                        ring_slot[std::size_t(y) * std::size_t(w) + std::size_t(x)] =
                            int(pixels.size() + added.size());
                        added.push_back(p);
                        break;
                    }
                }
            }
        pixels.insert(pixels.end(), added.begin(), added.end());
        slot = std::move(ring_slot);
    }
    return pixels;
}

cv::Mat referenceImage(const AamModel& model, const Vec& texture_normalised, double alpha, double beta)
{
    const int channels = model.channels;
    cv::Mat image(model.frame.height, model.frame.width, channels == 1 ? CV_32FC1 : CV_32FC3, cv::Scalar::all(0));
    for (const ReferencePixel& p : referenceRaster(model)) {
        float* px = image.ptr<float>(p.y) + p.x * channels;
        for (int c = 0; c < channels; ++c) {
            double g = 0;
            for (int k = 0; k < 3; ++k)
                if (p.weight[std::size_t(k)] != 0)
                    g += p.weight[std::size_t(k)] * texture_normalised[Eigen::Index(p.sample[std::size_t(k)]) * channels + c];
            px[c] = float(std::clamp(alpha * g + beta, 0.0, 255.0));
        }
    }
    return image;
}

void warpReferenceTriangles(const AamModel& model, const cv::Mat& reference, const Shape& shape,
                            const std::vector<int>& order, cv::Mat& out, cv::Mat& mask)
{
    const ReferenceFrame& f = model.frame;
    const int channels = reference.channels();
    CV_Assert(out.depth() == CV_8U && out.channels() == channels);
    CV_Assert(mask.type() == CV_8UC1 && mask.size() == out.size());
    double value[3];
    for (int index : order) {
        const Triangle& t = f.triangles[std::size_t(index)];
        const double rx[3] = {f.mean_shape[2 * t[0]], f.mean_shape[2 * t[1]], f.mean_shape[2 * t[2]]};
        const double ry[3] = {f.mean_shape[2 * t[0] + 1], f.mean_shape[2 * t[1] + 1], f.mean_shape[2 * t[2] + 1]};
        rasterTriangle(shape[2 * t[0]], shape[2 * t[0] + 1], shape[2 * t[1]], shape[2 * t[1] + 1], shape[2 * t[2]],
                       shape[2 * t[2] + 1], out.cols, out.rows, [&](int x, int y, double w0, double w1, double w2) {
                           double sx = w0 * rx[0] + w1 * rx[1] + w2 * rx[2];
                           double sy = w0 * ry[0] + w1 * ry[1] + w2 * ry[2];
                           sampleBilinearZero(reference, sx, sy, value);
                           std::uint8_t* px = out.ptr<std::uint8_t>(y) + x * channels;
                           for (int c = 0; c < channels; ++c)
                               px[c] = cv::saturate_cast<std::uint8_t>(value[c]);
                           mask.at<std::uint8_t>(y, x) = 255;
                       });
    }
}

cv::Mat warpReferenceToShape(const AamModel& model, const cv::Mat& reference, const Shape& shape, cv::Mat& out)
{
    cv::Mat mask(out.rows, out.cols, CV_8UC1, cv::Scalar(0));
    std::vector<int> every(model.frame.triangles.size());
    for (std::size_t i = 0; i < every.size(); ++i)
        every[i] = int(i);
    warpReferenceTriangles(model, reference, shape, every, out, mask);
    return mask;
}

cv::Mat renderShapeTexture(const AamModel& model, const Shape& reference_shape, const Vec& texture_normalised,
                           const Pose& pose, int width, int height, const cv::Scalar& background)
{
    if (width < 1 || height < 1 || width > 16384 || height > 16384)
        fail("render: frame size " + std::to_string(width) + "x" + std::to_string(height) + " is out of range");
    cv::Mat out(height, width, model.channels == 1 ? CV_8UC1 : CV_8UC3, background);
    cv::Mat reference = referenceImage(model, texture_normalised, model.alpha, model.beta);
    warpReferenceToShape(model, reference, placeShape(model, reference_shape, pose), out);
    return out;
}

Vec clampParams(const AamModel& model, const Vec& c, double limit_sd)
{
    if (c.size() != model.appearanceModes())
        fail("render: the model has " + std::to_string(model.appearanceModes()) + " appearance parameters, got " +
             std::to_string(c.size()));
    Vec sd = model.appearanceSd();
    Vec out(c.size());
    for (Eigen::Index k = 0; k < c.size(); ++k)
        out[k] = std::isfinite(c[k]) ? std::clamp(c[k], -limit_sd * sd[k], limit_sd * sd[k]) : 0.0;
    return out;
}

cv::Mat renderFloat(const AamModel& model, const Vec& c, const Pose& pose, int width, int height,
                    const cv::Scalar& background)
{
    Vec safe = clampParams(model, c, kClampSd);
    return renderShapeTexture(model, model.shapeFor(safe), model.textureFor(safe), pose, width, height, background);
}

}  // namespace aam
