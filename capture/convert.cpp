#include "convert.h"

#include "recording.h"

#include <opencv2/imgproc.hpp>

namespace aam::capture {

namespace {

std::uint8_t clampByte(int v)
{
    return std::uint8_t(v < 0 ? 0 : v > 255 ? 255 : v);
}

// Planar Y, U, V to RGB, BT.601 limited range (the coefficients OpenCV's own YUV conversions use,
// in 16.16 fixed point), for the layouts cv::cvtColor has no conversion for: 4:4:4, and 4:2:0
// with odd sides (chroma planes of ceil(w/2) x ceil(h/2)). `shift` is 1 for 4:2:0, 0 for 4:4:4.
void planarToRgb(const std::uint8_t* y, const std::uint8_t* u, const std::uint8_t* v, int w, int h,
                 std::size_t y_step, std::size_t c_step, int shift, cv::Mat& out)
{
    out.create(h, w, CV_8UC3);
    for (int r = 0; r < h; ++r) {
        const std::uint8_t* yr = y + std::size_t(r) * y_step;
        const std::uint8_t* ur = u + std::size_t(r >> shift) * c_step;
        const std::uint8_t* vr = v + std::size_t(r >> shift) * c_step;
        std::uint8_t* o = out.ptr<std::uint8_t>(r);
        for (int x = 0; x < w; ++x) {
            const int luma = 76309 * (int(yr[x]) - 16);
            const int cb = int(ur[x >> shift]) - 128, cr = int(vr[x >> shift]) - 128;
            o[3 * x + 0] = clampByte((luma + 104597 * cr + 32768) >> 16);
            o[3 * x + 1] = clampByte((luma - 25675 * cb - 53279 * cr + 32768) >> 16);
            o[3 * x + 2] = clampByte((luma + 132201 * cb + 32768) >> 16);
        }
    }
}

void convertPlanar(const FrameFormat& format, std::uint8_t* data, bool grey, cv::Mat& out)
{
    const int w = int(format.width), h = int(format.height);
    const std::size_t step = format.bytesPerLine;
    if (grey) {
        cv::Mat(h, w, CV_8UC1, data, step).copyTo(out);
        return;
    }
    const bool is420 = format.fourcc == kFourccYuv420;
    if (is420 && w % 2 == 0 && h % 2 == 0 && step == std::size_t(w)) {
        cv::cvtColor(cv::Mat(h + h / 2, w, CV_8UC1, data), out, cv::COLOR_YUV2RGB_I420);
        return;
    }
    const std::size_t plane = step * std::size_t(h), chroma = chromaPlaneBytes(format);
    const std::size_t c_step = is420 ? (step + 1) / 2 : step;
    planarToRgb(data, data + plane, data + plane + chroma, w, h, step, c_step, is420 ? 1 : 0, out);
}

}  // namespace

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
    } else if (format.fourcc == kFourccYuv420 || format.fourcc == kFourccYuv444) {
        convertPlanar(format, data, grey, out);
    } else if (format.fourcc == kFourccRgb24 || format.fourcc == kFourccBgr24) {
        const cv::Mat packed(h, w, CV_8UC3, data, step);
        const bool rgb = format.fourcc == kFourccRgb24;
        if (grey)
            cv::cvtColor(packed, out, rgb ? cv::COLOR_RGB2GRAY : cv::COLOR_BGR2GRAY);
        else if (rgb)
            packed.copyTo(out);
        else
            cv::cvtColor(packed, out, cv::COLOR_BGR2RGB);
    } else {
        return Status::error("no converter for " + fourccName(format.fourcc));
    }
    // Webcam luma runs 16..235 (limited range); a grey image wants 0..255. A GREY sensor's
    // output and RGB (from a camera's own ISP or libcamera) are full range already.
    const bool fullRange = format.fourcc == kFourccGrey || format.fourcc == kFourccRgb24 || format.fourcc == kFourccBgr24;
    if (grey && !fullRange)
        out.convertTo(out, CV_8U, 255.0 / 219.0, -16.0 * 255.0 / 219.0);
    if (!out.isContinuous())
        out = out.clone();
    return Status::ok();
}

}  // namespace aam::capture
