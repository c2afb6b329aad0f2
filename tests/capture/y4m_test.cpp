// The Y4M reader on streams that ffmpeg writes from a real photo (the bundled man): 4:2:0 (also
// at odd sides), 4:4:4 and mono are read and converted back to the photo; the layouts it cannot
// read are refused naming the colour space; damaged streams are refused naming the file, frame
// and byte; a pipe is read as a file is.
#include "convert.h"
#include "test_util.h"
#include "y4m_source.h"

#include <catch2/catch.hpp>
#include <opencv2/imgproc.hpp>

#include <cstdlib>
#include <fcntl.h>
#include <thread>
#include <unistd.h>

using namespace aam::capture;
using namespace aam::capture::test;

namespace {

const std::string kPhoto = std::string(AAM_DATA_DIR) + "/cootes/test/107_0782.png";

// ffmpeg writes `frames` copies of the photo, scaled to w x h, as a Y4M of `pix_fmt`, and the
// scaled photo as a PNG (the reference the reader's frames are compared with).
void makeStream(const TempDir& dir, const std::string& pix_fmt, int w, int h, const std::string& name, int frames = 2)
{
    const std::string scale = "scale=" + std::to_string(w) + ":" + std::to_string(h) + ":flags=bicubic";
    const std::string base = "ffmpeg -nostdin -loglevel error -y -i '" + kPhoto + "' -vf " + scale;
    REQUIRE(std::system((base + " '" + (dir / (name + ".png")) + "'").c_str()) == 0);
    REQUIRE(std::system(("ffmpeg -nostdin -loglevel error -y -loop 1 -i '" + (dir / (name + ".png")) + "' -frames:v " +
                         std::to_string(frames) + " -pix_fmt " + pix_fmt + " -strict -1 -f yuv4mpegpipe '" + (dir / (name + ".y4m")) +
                         "'")
                            .c_str()) == 0);
}

std::vector<cv::Mat> readAll(const std::string& path, FrameFormat& format, Status& last, ImageKind kind = ImageKind::Natural)
{
    std::unique_ptr<FrameSource> source;
    last = openY4m(path, source);
    std::vector<cv::Mat> images;
    if (!last.isOk())
        return images;
    format = source->format();
    Frame frame;
    while ((last = source->next(frame)).isOk()) {
        cv::Mat image;
        REQUIRE(convertFrame(format, frame, kind, image).isOk());
        images.push_back(image);
    }
    return images;
}

}  // namespace

TEST_CASE("y4m: 4:2:0, 4:4:4 and mono streams from ffmpeg read back as the photo", "[y4m]")
{
    TempDir dir;
    struct Case {
        std::string pix_fmt;
        int w, h;
        std::uint32_t fourcc;
        double min_psnr;
    };
    // 4:2:0 halves the colour resolution: lower PSNR against the full-colour photo than 4:4:4.
    const Case cases[] = {{"yuv420p", 160, 120, kFourccYuv420, 30},
                          {"yuv420p", 161, 121, kFourccYuv420, 30},
                          {"yuv444p", 161, 121, kFourccYuv444, 38},
                          {"gray", 160, 120, kFourccGrey, 38}};
    for (const Case& c : cases) {
        const std::string name = c.pix_fmt + "_" + std::to_string(c.w);
        DYNAMIC_SECTION(name)
        {
            makeStream(dir, c.pix_fmt, c.w, c.h, name, 3);
            FrameFormat format;
            Status last;
            const bool mono = c.fourcc == kFourccGrey;
            const auto images = readAll(dir / (name + ".y4m"), format, last);
            INFO(last.message());
            REQUIRE(last.isEnd());
            REQUIRE(images.size() == 3);
            CHECK(format.fourcc == c.fourcc);
            CHECK(int(format.width) == c.w);
            CHECK(int(format.height) == c.h);
            cv::Mat reference = readImage(dir / (name + ".png"));
            if (mono && reference.channels() == 3)
                cv::cvtColor(reference, reference, cv::COLOR_RGB2GRAY);
            for (const cv::Mat& image : images) {
                REQUIRE(image.size() == reference.size());
                REQUIRE(image.channels() == reference.channels());
                CHECK(psnr(image, reference) > c.min_psnr);
            }
        }
    }
}

TEST_CASE("y4m: layouts the reader cannot use are refused naming the colour space", "[y4m]")
{
    TempDir dir;
    for (const std::string pix_fmt : {"yuv422p", "yuv420p10le", "yuva444p", "gray16le", "yuv411p"}) {
        DYNAMIC_SECTION(pix_fmt)
        {
            makeStream(dir, pix_fmt, 64, 48, pix_fmt, 1);
            std::unique_ptr<FrameSource> source;
            const Status s = openY4m(dir / (pix_fmt + ".y4m"), source);
            INFO(s.message());
            REQUIRE(s.isError());
            CHECK(s.message().find(dir / (pix_fmt + ".y4m")) == 0);
            CHECK(s.message().find("is not supported") != std::string::npos);
            CHECK(s.message().find("-pix_fmt yuv420p") != std::string::npos);
        }
    }
}

TEST_CASE("y4m: damaged streams are refused naming the file, the frame and the byte", "[y4m]")
{
    TempDir dir;
    makeStream(dir, "yuv420p", 64, 48, "good", 2);
    const std::vector<std::uint8_t> good = readBytes(dir / "good.y4m");
    const std::size_t header = std::size_t(std::find(good.begin(), good.end(), '\n') - good.begin()) + 1;
    const std::size_t frame = 6 + 64 * 48 * 3 / 2;
    REQUIRE(good.size() == header + 2 * frame);

    auto expectError = [&](const std::vector<std::uint8_t>& bytes, const std::string& what, bool at_open) {
        const std::string path = dir / "bad.y4m";
        writeBytes(path, bytes);
        FrameFormat format;
        Status last;
        const auto images = readAll(path, format, last);
        INFO(last.message());
        REQUIRE(last.isError());
        CHECK(last.message().find(path) == 0);
        CHECK(last.message().find(what) != std::string::npos);
        CHECK(images.size() == (at_open ? 0u : 1u));
    };
    SECTION("cut inside the second frame")
    {
        expectError({good.begin(), good.end() - 100}, "frame 1 at byte " + std::to_string(header + frame) +
                                                           ": frame is truncated (" + std::to_string(frame - 6 - 100) +
                                                           " of " + std::to_string(frame - 6) + " bytes)",
                    false);
    }
    SECTION("a second frame without its FRAME line")
    {
        auto bytes = good;
        bytes[header + frame] = 'X';
        expectError(bytes, "expected \"FRAME\"", false);
    }
    SECTION("not Y4M at all: a PNG")
    {
        expectError(readBytes(dir / "good.png"), "not a Y4M stream", true);
    }
    SECTION("a header without a height")
    {
        const std::string text = "YUV4MPEG2 W64 F25:1 C420jpeg\nFRAME\n";
        expectError({text.begin(), text.end()}, "gives no height", true);
    }
    SECTION("a width beyond the frame size limit")
    {
        const std::string text = "YUV4MPEG2 W100000 H48 F25:1\n";
        expectError({text.begin(), text.end()}, "out of range", true);
    }
    SECTION("an empty file")
    {
        expectError({}, "empty input", true);
    }
    SECTION("a frame rate of zero (it used to be taken as 25 fps)")
    {
        for (const std::string rate : {"F0:0", "F25:0", "F0:1"}) {
            std::string text(good.begin(), good.end());
            text.replace(text.find("F25:1"), 5, rate);
            expectError({text.begin(), text.end()}, "invalid frame rate '" + rate + "'", true);
        }
    }
}

TEST_CASE("y4m: a stream on a pipe is read as the file is, frame for frame", "[y4m]")
{
    TempDir dir;
    makeStream(dir, "yuv420p", 96, 72, "piped", 4);
    const std::vector<std::uint8_t> bytes = readBytes(dir / "piped.y4m");
    int fds[2];
    REQUIRE(::pipe(fds) == 0);
    // Written in small pieces, so that headers and planes arrive split across reads.
    std::thread writer([&] {
        for (std::size_t at = 0; at < bytes.size(); at += 1000)
            if (::write(fds[1], bytes.data() + at, std::min<std::size_t>(1000, bytes.size() - at)) < 0)
                break;
        ::close(fds[1]);
    });
    std::unique_ptr<FrameSource> piped;
    const Status opened = openY4mFd(fds[0], "the pipe", piped);
    REQUIRE(opened.isOk());
    FrameFormat format;
    Status last;
    const auto from_file = readAll(dir / "piped.y4m", format, last);
    REQUIRE(from_file.size() == 4);
    Frame frame;
    std::size_t n = 0;
    Status s;
    while ((s = piped->next(frame)).isOk()) {
        cv::Mat image;
        REQUIRE(convertFrame(piped->format(), frame, ImageKind::Natural, image).isOk());
        REQUIRE(n < from_file.size());
        CHECK(cv::norm(image, from_file[n], cv::NORM_INF) == 0);
        CHECK(frame.sequence == n);
        ++n;
    }
    writer.join();
    CHECK(s.isEnd());
    CHECK(n == 4);
}
