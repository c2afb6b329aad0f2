// Writing pictures (PNG) atomically.
#pragma once

#include <opencv2/core.hpp>
#include <string>

namespace aam {

// Writes an 8-bit grey or RGB image as PNG through a temporary file and rename.
void writePng(const std::string& path, const cv::Mat& image_rgb_or_grey);

}  // namespace aam
