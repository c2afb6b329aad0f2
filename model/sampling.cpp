#include "sampling.h"

#include <algorithm>
#include <cmath>

namespace aam {

void sampleBilinear(const cv::Mat& image, double x, double y, double* out)
{
    CV_Assert(image.depth() == CV_8U && (image.channels() == 1 || image.channels() == 3));
    const int channels = image.channels();
    x = std::clamp(x, 0.0, double(image.cols - 1));
    y = std::clamp(y, 0.0, double(image.rows - 1));
    int x0 = int(std::floor(x)), y0 = int(std::floor(y));
    int x1 = std::min(x0 + 1, image.cols - 1), y1 = std::min(y0 + 1, image.rows - 1);
    double fx = x - x0, fy = y - y0;
    const std::uint8_t* r0 = image.ptr<std::uint8_t>(y0);
    const std::uint8_t* r1 = image.ptr<std::uint8_t>(y1);
    for (int c = 0; c < channels; ++c) {
        double top = r0[x0 * channels + c] * (1 - fx) + r0[x1 * channels + c] * fx;
        double bottom = r1[x0 * channels + c] * (1 - fx) + r1[x1 * channels + c] * fx;
        out[c] = top * (1 - fy) + bottom * fy;
    }
}

void sampleBilinearZero(const cv::Mat& image, double x, double y, double* out)
{
    CV_Assert(image.depth() == CV_32F && (image.channels() == 1 || image.channels() == 3));
    const int channels = image.channels();
    int x0 = int(std::floor(x)), y0 = int(std::floor(y));
    double fx = x - x0, fy = y - y0;
    for (int c = 0; c < channels; ++c)
        out[c] = 0;
    const double weights[4] = {(1 - fx) * (1 - fy), fx * (1 - fy), (1 - fx) * fy, fx * fy};
    const int xs[4] = {x0, x0 + 1, x0, x0 + 1}, ys[4] = {y0, y0, y0 + 1, y0 + 1};
    for (int k = 0; k < 4; ++k) {
        if (xs[k] < 0 || ys[k] < 0 || xs[k] >= image.cols || ys[k] >= image.rows || weights[k] == 0)
            continue;
        const float* px = image.ptr<float>(ys[k]) + xs[k] * channels;
        for (int c = 0; c < channels; ++c)
            out[c] += weights[k] * px[c];
    }
}

}  // namespace aam
