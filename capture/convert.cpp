#include "convert.h"

#include "recording.h"

#include <opencv2/imgproc.hpp>

namespace aam::capture {

Status convertFrame(const FrameFormat& format, const Frame& frame, ImageKind kind, cv::Mat& out)
{
    if (isCompressed(format.fourcc))
        return Status::error("frame " + std::to_string(frame.sequence) + ": " + fourccName(format.fourcc) +
                             " frames are JPEG images and are saved as they come, not converted");
    if (Status s = checkPayload(format, frame, "frame " + std::to_string(frame.sequence)); !s.isOk())
        return s;
    // The payload is only read; OpenCV's header type wants a non-const pointer.
    auto* data = const_cast<std::uint8_t*>(frame.payload.data());
    const int w = int(format.width), h = int(format.height);
    const std::size_t step = format.bytesPerLine;
    const bool grey = kind == ImageKind::Grey;
    if (format.fourcc == kFourccGrey) {
        cv::Mat(h, w, CV_8UC1, data, step).copyTo(out);
    } else if (format.fourcc == kFourccYuyv) {
        cv::Mat packed(h, w, CV_8UC2, data, step);
        cv::cvtColor(packed, out, grey ? cv::COLOR_YUV2GRAY_YUYV : cv::COLOR_YUV2RGB_YUYV);
    } else if (format.fourcc == kFourccNv12) {
        // Both planes share the line stride, so one header of 1.5 x height rows covers them.
        cv::Mat planes(h + h / 2, w, CV_8UC1, data, step);
        if (grey)
            planes.rowRange(0, h).copyTo(out);
        else
            cv::cvtColor(planes, out, cv::COLOR_YUV2RGB_NV12);
    } else {
        return Status::error("no converter for " + fourccName(format.fourcc));
    }
    // Webcam luma runs 16..235 (limited range); a grey image wants 0..255. A GREY sensor's
    // output is full range already.
    if (grey && format.fourcc != kFourccGrey)
        out.convertTo(out, CV_8U, 255.0 / 219.0, -16.0 * 255.0 / 219.0);
    if (!out.isContinuous())
        out = out.clone();
    return Status::ok();
}

}  // namespace aam::capture
