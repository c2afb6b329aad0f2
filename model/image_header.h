// An image's size from its file's header, read before the image is decoded: a small file can
// hold a huge picture (a PNG of 30000x30000 of one colour is under 1 MB and decodes to GBs).
#pragma once

#include <opencv2/core.hpp>
#include <optional>
#include <string>

namespace aam {

// Width and height from a PNG, JPEG, BMP or PNM (PBM, PGM, PPM) header; nothing for other
// formats or a header that does not parse (the decoder then says what is wrong).
std::optional<cv::Size> imageSizeFromHeader(const std::string& path);

// The most pixels a photo may have: a 10000x10000 photo's fit pyramid already takes about 550 MB.
constexpr double kMaxImagePixels = 100e6;

}  // namespace aam
