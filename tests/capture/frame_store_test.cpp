// The output folder: images named by sequence, a manifest that lists exactly the files
// present, and clear errors (with nothing half-written) when the folder cannot be used.
#include "frame_store.h"
#include "recording.h"
#include "test_util.h"

#include <catch2/catch.hpp>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <fstream>
#include <limits>
#include <unistd.h>

using namespace aam::capture;
using namespace aam::capture::test;

TEST_CASE("PNG encoding is lossless for grey and RGB", "[capture][store]")
{
    const auto sources = franckSources();
    std::vector<unsigned char> png;
    REQUIRE(encodePng(sources[0], png).isOk());
    const cv::Mat decoded = cv::imdecode(png, cv::IMREAD_UNCHANGED);
    cv::Mat rgb;
    cv::cvtColor(decoded, rgb, cv::COLOR_BGR2RGB);
    CHECK(psnr(rgb, sources[0]) == Approx(std::numeric_limits<double>::infinity()));
    cv::Mat grey;
    cv::cvtColor(sources[1], grey, cv::COLOR_RGB2GRAY);
    REQUIRE(encodePng(grey, png).isOk());
    CHECK(cv::norm(cv::imdecode(png, cv::IMREAD_UNCHANGED), grey, cv::NORM_INF) == 0);
}

TEST_CASE("saved frames and the manifest agree after every frame", "[capture][store]")
{
    TempDir dir;
    RecordingReader reader;
    REQUIRE(reader.open(fixture("franck_grey.aamrec")).isOk());
    FrameStore store;
    REQUIRE(store.open(dir / "out").isOk());
    CHECK(readManifest(dir / "out").empty());
    Frame frame;
    for (int i = 0; i < 3; ++i) {
        REQUIRE(reader.next(frame).isOk());
        REQUIRE(store.save(reader.format(), frame, ImageKind::Natural).isOk());
        const auto rows = readManifest(dir / "out");
        REQUIRE(rows.size() == std::size_t(i + 1));
        CHECK(rows.back().file == frameFileName(std::uint32_t(i), "png"));
        CHECK(rows.back().format == "GREY");
        CHECK(rows.back().channels == 1);
        CHECK(rows.back().timestampNs == frame.timestampNs);
        const cv::Mat saved = readImage(dir / "out" + "/" + rows.back().file);
        CHECK(saved.cols == 160);
        CHECK(std::vector<std::uint8_t>(saved.datastart, saved.dataend) == frame.payload);
    }
    CHECK(temporaries(dir / "out").empty());
}

TEST_CASE("MJPEG frames are kept as the camera's JPEG bytes", "[capture][store]")
{
    TempDir dir;
    RecordingReader reader;
    REQUIRE(reader.open(fixture("franck_mjpeg.aamrec")).isOk());
    FrameStore store;
    REQUIRE(store.open(dir.path()).isOk());
    Frame frame;
    REQUIRE(reader.next(frame).isOk());
    REQUIRE(store.save(reader.format(), frame, ImageKind::Natural).isOk());
    CHECK(readBytes(dir / "frame_000000.jpg") == frame.payload);
}

TEST_CASE("an output folder that cannot be made or written is a clear error", "[capture][store]")
{
    TempDir dir;
    std::ofstream(dir / "file") << "x";
    FrameStore store;
    const Status underFile = store.open(dir / "file/out");
    REQUIRE(underFile.isError());
    CHECK_THAT(underFile.message(), Catch::Contains("file/out: cannot create output folder"));
    const Status isFile = store.open(dir / "file");
    REQUIRE(isFile.isError());
    CHECK_THAT(isFile.message(), Catch::Contains("is not a folder"));
    const Status noParent = store.open(dir / "missing/out");
    CHECK_THAT(noParent.message(), Catch::Contains("No such file or directory"));
    if (geteuid() != 0) {  // root writes through permission bits
        std::filesystem::create_directory(dir / "ro");
        std::filesystem::permissions(dir / "ro", std::filesystem::perms::owner_read | std::filesystem::perms::owner_exec);
        const Status readOnly = store.open(dir / "ro");
        CHECK_THAT(readOnly.message(), Catch::Contains("not writable") && Catch::Contains("Permission denied"));
    }
}
