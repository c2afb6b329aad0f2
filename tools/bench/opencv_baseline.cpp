#include "opencv_baseline.h"

#include "error.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

namespace aam::bench {

namespace {

// A row vector (CV_32F) from an Eigen vector; a mode-major matrix (rows = modes) from the folded
// basis (columns = modes).
cv::Mat row(const Vec& v)
{
    cv::Mat m(1, int(v.size()), CV_32F);
    for (Eigen::Index i = 0; i < v.size(); ++i)
        m.at<float>(0, int(i)) = float(v[i]);
    return m;
}

cv::Mat modeRows(const Mat& basis, double scale)
{
    cv::Mat m(int(basis.cols()), int(basis.rows()), CV_32F);
    for (Eigen::Index j = 0; j < basis.cols(); ++j)
        for (Eigen::Index i = 0; i < basis.rows(); ++i)
            m.at<float>(int(j), int(i)) = float(scale * basis(i, j));
    return m;
}

}  // namespace

OpenCvBaseline::OpenCvBaseline(const AamModel& model) : model_(model)
{
    if (model.frame.sampling != Sampling::Dense)
        fail("opencv baseline: dense models only");
    shape_.mean = row(model.shape.mean);
    shape_.eigenvectors = modeRows(model.shapeFromC(), 1.0);
    // The photometric de-normalisation folded in, as the runtime does: g = alpha g_n + beta.
    texture_.mean = row(model.alpha * model.texture.mean + Vec::Constant(model.texture.mean.size(), model.beta));
    texture_.eigenvectors = modeRows(model.textureFromC(), model.alpha);
    for (const SamplePoint& s : model.frame.samples)
        sample_pixel_.push_back({int(std::lround(s.x)), int(std::lround(s.y))});
}

cv::Mat OpenCvBaseline::render(const Vec& c, const Pose& pose, int width, int height) const
{
    const cv::Mat params = row(clampParams(model_, c));
    const cv::Mat shape = shape_.backProject(params), texture = texture_.backProject(params);
    const int channels = model_.channels, type = channels == 1 ? CV_8UC1 : CV_8UC3;

    cv::Mat reference(model_.frame.height, model_.frame.width, type, cv::Scalar::all(0));
    const float* g = texture.ptr<float>(0);
    for (std::size_t i = 0; i < sample_pixel_.size(); ++i) {
        std::uint8_t* px = reference.ptr<std::uint8_t>(sample_pixel_[i].y) + sample_pixel_[i].x * channels;
        for (int k = 0; k < channels; ++k)
            px[k] = cv::saturate_cast<std::uint8_t>(g[i * std::size_t(channels) + std::size_t(k)]);
    }

    Shape reference_shape(shape.cols);
    for (int i = 0; i < shape.cols; ++i)
        reference_shape[i] = shape.at<float>(0, i);
    const Shape placed = placeShape(model_, reference_shape, pose);
    cv::Mat out(height, width, type, cv::Scalar::all(0));
    const cv::Rect frame(0, 0, width, height), source_frame(0, 0, reference.cols, reference.rows);
    for (const Triangle& t : model_.frame.triangles) {
        std::vector<cv::Point2f> src(3), dst(3);
        for (int k = 0; k < 3; ++k) {
            const int p = t[std::size_t(k)];
            src[std::size_t(k)] = {float(model_.frame.mean_shape[2 * p]), float(model_.frame.mean_shape[2 * p + 1])};
            dst[std::size_t(k)] = {float(placed[2 * p]), float(placed[2 * p + 1])};
        }
        const cv::Rect from = cv::boundingRect(src) & source_frame, to = cv::boundingRect(dst) & frame;
        if (from.empty() || to.empty())
            continue;
        std::vector<cv::Point2f> src_local(3), dst_local(3);
        std::vector<cv::Point> mask_corners(3);
        for (int k = 0; k < 3; ++k) {
            src_local[std::size_t(k)] = src[std::size_t(k)] - cv::Point2f(float(from.x), float(from.y));
            dst_local[std::size_t(k)] = dst[std::size_t(k)] - cv::Point2f(float(to.x), float(to.y));
            mask_corners[std::size_t(k)] = {int(std::lround(dst_local[std::size_t(k)].x)), int(std::lround(dst_local[std::size_t(k)].y))};
        }
        cv::Mat warped;
        cv::warpAffine(reference(from), warped, cv::getAffineTransform(src_local, dst_local), to.size(), cv::INTER_LINEAR,
                       cv::BORDER_REFLECT_101);
        cv::Mat mask(to.size(), CV_8UC1, cv::Scalar(0));
        cv::fillConvexPoly(mask, mask_corners, cv::Scalar(255));
        warped.copyTo(out(to), mask);
    }
    return out;
}

}  // namespace aam::bench
