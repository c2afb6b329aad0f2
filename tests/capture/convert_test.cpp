// Frame conversion against known pixel values: the BT.601 limited-range codes of black, white
// and the 100% primaries (as in the ITU/SMPTE colour-bar tables) must come back as those colours.
#include "convert.h"

#include <catch2/catch.hpp>

using namespace aam::capture;

namespace {

struct Code {
    std::uint8_t y, u, v;
    int r, g, b;
};
// Y'CbCr of 100% colours in BT.601 with 16-235 luma and 16-240 chroma.
const Code kBars[] = {
    {16, 128, 128, 0, 0, 0},       // black
    {235, 128, 128, 255, 255, 255},  // white
    {81, 90, 240, 255, 0, 0},      // red
    {145, 54, 34, 0, 255, 0},      // green
    {41, 240, 110, 0, 0, 255},     // blue
    {210, 16, 146, 255, 255, 0},   // yellow
};

void requireColour(const cv::Mat& rgb, int x, int y, const Code& code)
{
    const cv::Vec3b p = rgb.at<cv::Vec3b>(y, x);
    INFO("pixel " << x << "," << y << " from Y=" << int(code.y) << " U=" << int(code.u) << " V=" << int(code.v) << " is "
                  << int(p[0]) << "," << int(p[1]) << "," << int(p[2]));
    CHECK(std::abs(p[0] - code.r) <= 2);
    CHECK(std::abs(p[1] - code.g) <= 2);
    CHECK(std::abs(p[2] - code.b) <= 2);
}

}  // namespace

TEST_CASE("YUYV known colours convert to RGB, line padding ignored", "[capture][convert]")
{
    // One bar per 2-pixel macropixel, 6 bars wide, 2 lines, 8 bytes of padding a line.
    const int width = 12, height = 2, stride = width * 2 + 8;
    FrameFormat format{kFourccYuyv, width, height, stride};
    Frame frame;
    frame.payload.assign(std::size_t(stride) * height, 0xAA);
    for (int y = 0; y < height; ++y)
        for (int i = 0; i < 6; ++i) {
            std::uint8_t* p = frame.payload.data() + y * stride + i * 4;
            p[0] = kBars[i].y, p[1] = kBars[i].u, p[2] = kBars[i].y, p[3] = kBars[i].v;
        }
    cv::Mat rgb;
    REQUIRE(convertFrame(format, frame, ImageKind::Natural, rgb).isOk());
    REQUIRE(rgb.type() == CV_8UC3);
    REQUIRE(rgb.cols == width);
    REQUIRE(rgb.rows == height);
    for (int y = 0; y < height; ++y)
        for (int i = 0; i < 6; ++i) {
            requireColour(rgb, 2 * i, y, kBars[i]);
            requireColour(rgb, 2 * i + 1, y, kBars[i]);
        }
}

TEST_CASE("YUYV to grey gives each pixel's full-range luma", "[capture][convert]")
{
    FrameFormat format{kFourccYuyv, 4, 1, 8};
    Frame frame;
    frame.payload = {16, 90, 235, 240, 81, 54, 145, 34};
    cv::Mat grey;
    REQUIRE(convertFrame(format, frame, ImageKind::Grey, grey).isOk());
    REQUIRE(grey.type() == CV_8UC1);
    // Black, white, and the BT.601 luma of pure red (0.299 x 255) and green (0.587 x 255).
    CHECK(grey.at<std::uint8_t>(0, 0) == 0);
    CHECK(grey.at<std::uint8_t>(0, 1) == 255);
    CHECK(grey.at<std::uint8_t>(0, 2) == 76);
    CHECK(grey.at<std::uint8_t>(0, 3) == 150);
}

TEST_CASE("NV12 known colours convert to RGB, both planes strided", "[capture][convert]")
{
    // Three 2x2 blocks: red, green, blue; lines padded to 8 bytes.
    const int width = 6, height = 2, stride = 8;
    FrameFormat format{kFourccNv12, width, height, stride};
    Frame frame;
    frame.payload.assign(std::size_t(stride) * height * 3 / 2, 0x55);
    const Code* bars[] = {&kBars[2], &kBars[3], &kBars[4]};
    for (int i = 0; i < 3; ++i) {
        for (int y = 0; y < 2; ++y)
            for (int x = 0; x < 2; ++x)
                frame.payload[y * stride + 2 * i + x] = bars[i]->y;
        frame.payload[height * stride + 2 * i] = bars[i]->u;
        frame.payload[height * stride + 2 * i + 1] = bars[i]->v;
    }
    cv::Mat rgb;
    REQUIRE(convertFrame(format, frame, ImageKind::Natural, rgb).isOk());
    REQUIRE(rgb.size() == cv::Size(width, height));
    for (int i = 0; i < 3; ++i)
        for (int y = 0; y < 2; ++y)
            for (int x = 0; x < 2; ++x)
                requireColour(rgb, 2 * i + x, y, *bars[i]);
}

TEST_CASE("GREY copies the pixels and drops line padding", "[capture][convert]")
{
    FrameFormat format{kFourccGrey, 3, 2, 5};
    Frame frame;
    frame.payload = {1, 2, 3, 99, 99, 4, 5, 6, 99, 99};
    cv::Mat grey;
    REQUIRE(convertFrame(format, frame, ImageKind::Natural, grey).isOk());
    REQUIRE(grey.isContinuous());
    const std::vector<std::uint8_t> pixels(grey.datastart, grey.dataend);
    CHECK(pixels == std::vector<std::uint8_t>{1, 2, 3, 4, 5, 6});
}

TEST_CASE("RGB24 and BGR24 come out as R, G, B, line padding dropped, and grey is full-range luma", "[capture][convert]")
{
    // Two pixels a row, two rows, 7 bytes a line (one byte of padding): red, green / blue, white.
    const std::vector<std::uint8_t> rgb = {255, 0, 0, 0, 255, 0, 99, 0, 0, 255, 255, 255, 255, 99};
    const std::vector<std::uint8_t> bgr = {0, 0, 255, 0, 255, 0, 99, 255, 0, 0, 255, 255, 255, 99};
    const std::vector<std::uint8_t> wanted = {255, 0, 0, 0, 255, 0, 0, 0, 255, 255, 255, 255};
    for (const auto& [fourcc, payload] : {std::pair{kFourccRgb24, rgb}, std::pair{kFourccBgr24, bgr}}) {
        INFO(fourccName(fourcc));
        Frame frame;
        frame.payload = payload;
        cv::Mat out;
        REQUIRE(convertFrame({fourcc, 2, 2, 7}, frame, ImageKind::Natural, out).isOk());
        REQUIRE(out.type() == CV_8UC3);
        REQUIRE(out.isContinuous());
        CHECK(std::vector<std::uint8_t>(out.datastart, out.dataend) == wanted);
        REQUIRE(convertFrame({fourcc, 2, 2, 7}, frame, ImageKind::Grey, out).isOk());
        REQUIRE(out.type() == CV_8UC1);
        // BT.601 weights (0.299, 0.587, 0.114) of full-range RGB, not stretched like YUV luma.
        const std::vector<std::uint8_t> luma(out.datastart, out.dataend);
        CHECK(std::abs(int(luma[0]) - 76) <= 1);
        CHECK(std::abs(int(luma[1]) - 150) <= 1);
        CHECK(std::abs(int(luma[2]) - 29) <= 1);
        CHECK(int(luma[3]) == 255);
    }
}

TEST_CASE("conversion refuses payloads of the wrong size and JPEG frames", "[capture][convert]")
{
    cv::Mat out;
    Frame frame;
    frame.sequence = 7;
    frame.payload.assign(10, 0);
    const Status wrongSize = convertFrame({kFourccYuyv, 4, 2, 8}, frame, ImageKind::Natural, out);
    REQUIRE(wrongSize.isError());
    CHECK_THAT(wrongSize.message(), Catch::Contains("frame 7") && Catch::Contains("16 bytes"));
    frame.payload = {0xff, 0xd8, 0xff, 0xd9};
    CHECK(convertFrame({kFourccMjpeg, 4, 2, 0}, frame, ImageKind::Natural, out).isError());
}

TEST_CASE("format names and validation", "[capture][format]")
{
    CHECK(parseFormatName("YUYV") == kFourccYuyv);
    CHECK(parseFormatName("mjpeg") == kFourccMjpeg);
    CHECK(parseFormatName("gray") == kFourccGrey);
    CHECK(parseFormatName("nv12") == kFourccNv12);
    CHECK_FALSE(parseFormatName("rgb565").has_value());
    CHECK(fourccName(kFourccYuyv) == "YUYV");
    CHECK(fourccName(0x01020304) == "0x01020304");
    CHECK(validate({kFourccYuyv, 640, 480, 1280}, "x").isOk());
    CHECK(validate({kFourccYuyv, 641, 480, 1282}, "x").isError());  // odd width cannot hold 4:2:2 pairs
    CHECK(validate({kFourccYuyv, 640, 480, 1000}, "x").isError());  // line shorter than its pixels
    CHECK(validate({kFourccGrey, 0, 480, 0}, "x").isError());
    CHECK(validate({kFourccNv12, 640, 481, 640}, "x").isError());
    CHECK(validate({makeFourcc('R', 'G', 'B', 'P'), 640, 480, 1280}, "cam").message().find("unsupported pixel format RGBP") !=
          std::string::npos);  // RGB565 (vivid offers it) has no converter
    CHECK(parseFormatName("rgb24") == kFourccRgb24);
    CHECK(parseFormatName("BGR3") == kFourccBgr24);
    CHECK(fourccName(kFourccRgb24) == "RGB3");
    CHECK(validate({kFourccRgb24, 641, 481, 1923}, "x").isOk());  // packed RGB has no parity rule
    CHECK(validate({kFourccBgr24, 640, 480, 1280}, "x").isError());  // 2 bytes a pixel cannot hold it
    CHECK(uncompressedFrameBytes({kFourccBgr24, 640, 480, 1920}) == 640 * 480 * 3);
    CHECK(uncompressedFrameBytes({kFourccNv12, 640, 480, 640}) == 640 * 480 * 3 / 2);
}
