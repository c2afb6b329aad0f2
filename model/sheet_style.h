// What the picture sheets share (the 2D model's sheets.cpp, the 3D shape's pose3d/sheets3d.cpp):
// one background, one ink, one label style, and faces brought to RGB so that grey and colour
// models' cells sit on one sheet.
#pragma once

#include <opencv2/imgproc.hpp>

#include <string>

namespace aam::sheet {

inline const cv::Scalar kBackground(235, 235, 235);
inline const cv::Scalar kInk(30, 30, 30);

inline void label(cv::Mat& img, const std::string& text, cv::Point at, double size = 0.5)
{
    cv::putText(img, text, at, cv::FONT_HERSHEY_SIMPLEX, size, kInk, 1, cv::LINE_AA);
}

inline cv::Mat asRgb(const cv::Mat& m)
{
    if (m.channels() == 3)
        return m;
    cv::Mat rgb;
    cv::cvtColor(m, rgb, cv::COLOR_GRAY2RGB);
    return rgb;
}

}  // namespace aam::sheet
