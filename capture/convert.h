// Conversion of raw frames to 8-bit images with OpenCV imgproc: YUYV, NV12 and planar YU12/YM24
// (BT.601 limited range, as webcams send them and ffmpeg writes Y4M) to RGB, GREY as is, packed
// RGB24/BGR24 (full range) to RGB; any of them to grey on request (the luma, stretched from
// 16..235 to 0..255 for the YUV formats; BT.601 weights of full-range RGB).
// MJPEG payloads are JPEG files already and are not decoded here.
#pragma once

#include "frame.h"
#include "pixel_format.h"
#include "capture_status.h"

#include <opencv2/core.hpp>

namespace aam::capture {

enum class ImageKind { Natural, Grey };  // Natural: RGB for colour formats, grey for GREY

// `out` becomes CV_8UC3 (R, G, B order) or CV_8UC1, continuous, width x height.
Status convertFrame(const FrameFormat& format, const Frame& frame, ImageKind kind, cv::Mat& out);

}  // namespace aam::capture
