// Bilinear interpolation: the sample points do not fall on whole pixels.
#pragma once

#include <opencv2/core.hpp>

namespace aam {

// Samples an 8-bit image (1 or 3 channels) at (x, y), integer coordinates being pixel centres.
// Coordinates outside the image are clamped to the border (a landmark may sit on the edge).
void sampleBilinear(const cv::Mat& image, double x, double y, double* out);

// Samples a float image (CV_32FC1 or CV_32FC3); neighbours outside the image count as 0.
void sampleBilinearZero(const cv::Mat& image, double x, double y, double* out);

}  // namespace aam
