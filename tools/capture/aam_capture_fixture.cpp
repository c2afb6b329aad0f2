// aam-capture-fixture: makes the recordings the capture tests replay, from real photos.
//   aam-capture-fixture --format yuyv --width 160 --height 128 --out franck_yuyv.aamrec a.jpg b.jpg ...
// Each image is scaled to the size with INTER_AREA (the tests scale the sources the same way)
// and converted to the format: YUYV and NV12 with BT.601 limited-range coefficients, which is
// what webcams send and what the converters undo; GREY as OpenCV's luma; MJPEG as a JPEG at
// --quality. Frames are 1/30 s apart.
#include "pixel_format.h"
#include "recording.h"

#include <CLI/CLI.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <iostream>

namespace {

using namespace aam::capture;

std::uint8_t clampByte(double v)
{
    return std::uint8_t(std::clamp(std::lround(v), 0l, 255l));
}

struct Yuv {
    double y, u, v;
};

Yuv bt601Limited(const cv::Vec3b& rgb)
{
    const double r = rgb[0], g = rgb[1], b = rgb[2];
    return {16 + (65.481 * r + 128.553 * g + 24.966 * b) / 255, 128 + (-37.797 * r - 74.203 * g + 112.0 * b) / 255,
            128 + (112.0 * r - 93.786 * g - 18.214 * b) / 255};
}

std::vector<std::uint8_t> toYuyv(const cv::Mat& rgb)
{
    std::vector<std::uint8_t> out;
    out.reserve(std::size_t(rgb.cols) * rgb.rows * 2);
    for (int y = 0; y < rgb.rows; ++y)
        for (int x = 0; x < rgb.cols; x += 2) {
            const Yuv a = bt601Limited(rgb.at<cv::Vec3b>(y, x)), b = bt601Limited(rgb.at<cv::Vec3b>(y, x + 1));
            out.insert(out.end(), {clampByte(a.y), clampByte((a.u + b.u) / 2), clampByte(b.y), clampByte((a.v + b.v) / 2)});
        }
    return out;
}

std::vector<std::uint8_t> toNv12(const cv::Mat& rgb)
{
    const std::size_t plane = std::size_t(rgb.cols) * rgb.rows;
    std::vector<std::uint8_t> out(plane + plane / 2);
    for (int y = 0; y < rgb.rows; ++y)
        for (int x = 0; x < rgb.cols; ++x)
            out[std::size_t(y) * rgb.cols + x] = clampByte(bt601Limited(rgb.at<cv::Vec3b>(y, x)).y);
    for (int y = 0; y < rgb.rows; y += 2)
        for (int x = 0; x < rgb.cols; x += 2) {
            double u = 0, v = 0;
            for (int dy = 0; dy < 2; ++dy)
                for (int dx = 0; dx < 2; ++dx) {
                    const Yuv p = bt601Limited(rgb.at<cv::Vec3b>(y + dy, x + dx));
                    u += p.u / 4;
                    v += p.v / 4;
                }
            std::uint8_t* uv = out.data() + plane + std::size_t(y / 2) * rgb.cols + x;
            uv[0] = clampByte(u);
            uv[1] = clampByte(v);
        }
    return out;
}

std::vector<std::uint8_t> encode(const cv::Mat& rgb, std::uint32_t fourcc, int quality)
{
    if (fourcc == kFourccYuyv)
        return toYuyv(rgb);
    if (fourcc == kFourccNv12)
        return toNv12(rgb);
    if (fourcc == kFourccGrey) {
        cv::Mat grey;
        cv::cvtColor(rgb, grey, cv::COLOR_RGB2GRAY);
        return {grey.datastart, grey.dataend};
    }
    cv::Mat bgr;
    cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
    std::vector<std::uint8_t> jpeg;
    cv::imencode(".jpg", bgr, jpeg, {cv::IMWRITE_JPEG_QUALITY, quality});
    return jpeg;
}

}  // namespace

int main(int argc, char** argv)
{
    std::string formatName = "yuyv", out;
    unsigned width = 160, height = 128;
    int quality = 90;
    std::vector<std::string> images;
    CLI::App app{"aam-capture-fixture: make a capture recording from photos"};
    app.add_option("--format", formatName, "yuyv, nv12, grey or mjpeg");
    app.add_option("--width", width)->check(CLI::Range(2u, kMaxDimension));
    app.add_option("--height", height)->check(CLI::Range(2u, kMaxDimension));
    app.add_option("--quality", quality, "JPEG quality for mjpeg")->check(CLI::Range(1, 100));
    app.add_option("--out", out, "Recording to write")->required();
    app.add_option("images", images, "Photos, one frame each")->required();
    CLI11_PARSE(app, argc, argv);

    const auto fourcc = parseFormatName(formatName);
    if (!fourcc) {
        std::cerr << "aam-capture-fixture: unknown format " << formatName << "\n";
        return 2;
    }
    FrameFormat format{*fourcc, width, height, minBytesPerLine(*fourcc, width)};
    RecordingWriter writer;
    if (Status s = writer.create(out, format); !s.isOk()) {
        std::cerr << "aam-capture-fixture: " << s.message() << "\n";
        return 1;
    }
    for (std::size_t i = 0; i < images.size(); ++i) {
        const cv::Mat bgr = cv::imread(images[i], cv::IMREAD_COLOR);
        if (bgr.empty()) {
            std::cerr << "aam-capture-fixture: " << images[i] << ": cannot read image\n";
            return 1;
        }
        cv::Mat small, rgb;
        cv::resize(bgr, small, cv::Size(int(width), int(height)), 0, 0, cv::INTER_AREA);
        cv::cvtColor(small, rgb, cv::COLOR_BGR2RGB);
        Frame frame;
        frame.sequence = std::uint32_t(i);
        frame.timestampNs = 1000000000ull + i * 33333333ull;
        frame.payload = encode(rgb, *fourcc, quality);
        if (Status s = writer.append(frame); !s.isOk()) {
            std::cerr << "aam-capture-fixture: " << s.message() << "\n";
            return 1;
        }
    }
    if (Status s = writer.finish(); !s.isOk()) {
        std::cerr << "aam-capture-fixture: " << s.message() << "\n";
        return 1;
    }
    return 0;
}
