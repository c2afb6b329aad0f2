// The V4L2 code path of aam-capture against the project's LD_PRELOAD fake device
// (tests/capture/fake_v4l2.cpp), which serves the franck recordings through open, ioctl, mmap
// and poll and injects the faults a real camera and driver produce.
#include "recording.h"
#include "test_util.h"

#include <catch2/catch.hpp>

using namespace aam::capture;
using namespace aam::capture::test;

namespace {

const char* kDevice = "/dev/video42";

std::vector<Frame> fixtureFrames(const std::string& name)
{
    RecordingReader reader;
    if (!reader.open(fixture(name)).isOk())
        throw std::runtime_error("cannot open fixture " + name);
    std::vector<Frame> frames;
    Frame frame;
    while (reader.next(frame).isOk())
        frames.push_back(frame);
    return frames;
}

// Every saved frame must be the franck photo the fake served for its sequence number.
void requireFramesMatchSources(const std::string& dir, std::size_t expected)
{
    const auto rows = readManifest(dir);
    REQUIRE(rows.size() == expected);
    const auto sources = franckSources();
    for (const auto& row : rows) {
        INFO(row.file);
        CHECK(row.file == "frame_" + std::string(6 - std::to_string(row.sequence).size(), '0') +
                              std::to_string(row.sequence) + ".png");
        CHECK(psnr(readImage(dir + "/" + row.file), sources[row.sequence % sources.size()]) >= 32);
    }
    CHECK(temporaries(dir).empty());
}

std::vector<unsigned> sequences(const std::string& dir)
{
    std::vector<unsigned> seq;
    for (const auto& row : readManifest(dir))
        seq.push_back(row.sequence);
    return seq;
}

}  // namespace

TEST_CASE("streams YUYV frames from the fake device through mmap", "[capture][v4l2]")
{
    TempDir dir;
    const RunResult r = runCaptureOnFakeDevice(kDevice, fixture("franck_yuyv.aamrec"), "",
                                               {"--device", kDevice, "--count", "6", "--out", dir / "out", "-v"});
    INFO(r.err);
    REQUIRE(r.exitCode == 0);
    CHECK_THAT(r.err, Catch::Contains("streaming 160x128 YUYV (320 bytes per line) with 4 buffers"));
    requireFramesMatchSources(dir / "out", 6);  // the fake loops the 4 recorded frames
    CHECK(sequences(dir / "out") == std::vector<unsigned>{0, 1, 2, 3, 4, 5});
}

TEST_CASE("aam-capture --list shows the device's formats, sizes and rates", "[capture][v4l2]")
{
    const RunResult r = runCaptureOnFakeDevice(kDevice, fixture("franck_yuyv.aamrec"), "", {"--list", "--device", kDevice});
    INFO(r.err);
    REQUIRE(r.exitCode == 0);
    CHECK_THAT(r.out, Catch::Contains("/dev/video42: aam fake camera (driver aam_fake_v4l2") &&
                          Catch::Contains("YUYV 'recorded YUYV'") && Catch::Contains("160x128 @ 30 fps"));
    // What aam-capture cannot convert is only counted (vivid offers about 400 lines of it).
    CHECK_THAT(r.out, !Catch::Contains("BA81") && Catch::Contains("1 more format aam-capture cannot use: --list-all"));
}

TEST_CASE("aam-capture --list-all shows every format, the unusable ones marked", "[capture][v4l2]")
{
    const RunResult r =
        runCaptureOnFakeDevice(kDevice, fixture("franck_yuyv.aamrec"), "", {"--list-all", "--device", kDevice});
    INFO(r.err);
    REQUIRE(r.exitCode == 0);
    CHECK_THAT(r.out, Catch::Contains("YUYV 'recorded YUYV'") &&
                          Catch::Contains("BA81 'raw Bayer' (not supported by aam-capture)"));
}

TEST_CASE("EINTR from poll and EAGAIN from DQBUF are retried, not failures", "[capture][v4l2]")
{
    TempDir dir;
    const RunResult r = runCaptureOnFakeDevice(kDevice, fixture("franck_yuyv.aamrec"), "eintr@0,eintr@1,eagain@1,eagain@3",
                                               {"--device", kDevice, "--count", "5", "--out", dir / "out"});
    INFO(r.err);
    REQUIRE(r.exitCode == 0);
    CHECK(r.err == "aam-capture: saved 5 frames (160x128 YUYV (320 bytes per line)) to " + (dir / "out") + "\n");  // no warning
    requireFramesMatchSources(dir / "out", 5);
}

TEST_CASE("short, flagged and oversized frames are dropped with a warning", "[capture][v4l2]")
{
    TempDir dir;
    const RunResult r = runCaptureOnFakeDevice(kDevice, fixture("franck_yuyv.aamrec"), "short@1,error@3,oversize@4",
                                               {"--device", kDevice, "--count", "4", "--out", dir / "out"});
    INFO(r.err);
    REQUIRE(r.exitCode == 0);
    CHECK_THAT(r.err, Catch::Contains("dropped frame 1: short frame (20480 of 40960 bytes)"));
    CHECK_THAT(r.err, Catch::Contains("dropped frame 3: the driver marked it corrupt"));
    CHECK_THAT(r.err, Catch::Contains("dropped frame 4: driver claims"));
    CHECK(sequences(dir / "out") == std::vector<unsigned>{0, 2, 5, 6});
    requireFramesMatchSources(dir / "out", 4);
}

TEST_CASE("a format the driver adjusts is reported and used", "[capture][v4l2]")
{
    TempDir dir;
    const RunResult r =
        runCaptureOnFakeDevice(kDevice, fixture("franck_yuyv.aamrec"), "",
                               {"--device", kDevice, "--format", "mjpeg", "--width", "640", "--height", "480", "--fps",
                                "15", "--count", "2", "--out", dir / "out"});
    INFO(r.err);
    REQUIRE(r.exitCode == 0);
    CHECK_THAT(r.err, Catch::Contains("driver chose YUYV instead of MJPG"));
    CHECK_THAT(r.err, Catch::Contains("driver adjusted 640x480 to 160x128"));
    CHECK_THAT(r.err, Catch::Contains("driver set 30.000000 fps instead of 15.000000"));
    requireFramesMatchSources(dir / "out", 2);
}

TEST_CASE("driver sizes of zero are replaced by the format's own", "[capture][v4l2]")
{
    TempDir dir;
    const RunResult r = runCaptureOnFakeDevice(kDevice, fixture("franck_yuyv.aamrec"), "zero-sizes",
                                               {"--device", kDevice, "--count", "2", "--out", dir / "out"});
    INFO(r.err);
    REQUIRE(r.exitCode == 0);
    CHECK_THAT(r.err, Catch::Contains("driver reported 0 bytes per line, using 320"));
    requireFramesMatchSources(dir / "out", 2);
}

TEST_CASE("a camera that vanishes mid-stream keeps every frame already saved", "[capture][v4l2][errors]")
{
    for (const char* fault : {"eio@3", "enodev@3"}) {
        INFO(fault);
        TempDir dir;
        const RunResult r =
            runCaptureOnFakeDevice(kDevice, fixture("franck_yuyv.aamrec"), fault,
                                   {"--device", kDevice, "--count", "8", "--out", dir / "out", "--record", dir / "r.aamrec"});
        INFO(r.err);
        CHECK(r.exitCode == 1);
        CHECK_THAT(r.err, Catch::Contains("/dev/video42: camera vanished while streaming (VIDIOC_DQBUF: " +
                                          std::string(fault[1] == 'i' ? "EIO" : "ENODEV")) &&
                              Catch::Contains("after 3 frames"));
        requireFramesMatchSources(dir / "out", 3);
        RecordingReader reader;
        REQUIRE(reader.open(dir / "r.aamrec").isOk());
        Frame frame;
        const auto served = fixtureFrames("franck_yuyv.aamrec");
        for (int i = 0; i < 3; ++i) {
            REQUIRE(reader.next(frame).isOk());
            CHECK(frame.payload == served[std::size_t(i)].payload);
        }
        CHECK(reader.next(frame).isEnd());
    }
}

TEST_CASE("no frame within the timeout is an error after the frames that came", "[capture][v4l2][errors]")
{
    TempDir dir;
    const RunResult r = runCaptureOnFakeDevice(kDevice, fixture("franck_yuyv.aamrec"), "stall@2",
                                               {"--device", kDevice, "--count", "5", "--timeout", "300", "--out", dir / "out"});
    CHECK(r.exitCode == 1);
    CHECK_THAT(r.err, Catch::Contains("/dev/video42: no frame within 300 ms (after 2 frames)"));
    requireFramesMatchSources(dir / "out", 2);
}

TEST_CASE("MJPEG frames from the device are saved as the camera's JPEG", "[capture][v4l2]")
{
    TempDir dir;
    const RunResult r = runCaptureOnFakeDevice(kDevice, fixture("franck_mjpeg.aamrec"), "",
                                               {"--device", kDevice, "--count", "4", "--out", dir / "out"});
    INFO(r.err);
    REQUIRE(r.exitCode == 0);
    const auto served = fixtureFrames("franck_mjpeg.aamrec");
    const auto rows = readManifest(dir / "out");
    REQUIRE(rows.size() == 4);
    for (std::size_t i = 0; i < 4; ++i) {
        CHECK(rows[i].format == "MJPG");
        CHECK(readBytes(dir / "out/" + rows[i].file) == served[i].payload);
    }
}

TEST_CASE("a full disk stops the capture with nothing half-written", "[capture][v4l2][errors]")
{
    TempDir dir;
    std::filesystem::create_directory(dir / "out");
    // Room for the empty manifest and about two PNGs (each near 30 kB) with their manifests.
    const RunResult r = runCaptureOnFakeDevice(
        kDevice, fixture("franck_yuyv.aamrec"), "", {"--device", kDevice, "--count", "10", "--out", dir / "out"},
        {{"AAM_FAKE_FULL_DISK_DIR", dir / "out"}, {"AAM_FAKE_FULL_DISK_BYTES", "70000"}});
    INFO(r.err);
    CHECK(r.exitCode == 1);
    CHECK_THAT(r.err, Catch::Contains("No space left on device"));
    const auto rows = readManifest(dir / "out");
    CHECK(rows.size() >= 1);
    CHECK(rows.size() < 10);
    requireFramesMatchSources(dir / "out", rows.size());
    // Exactly the listed images and the manifest: no partial image under any name.
    std::size_t files = 0;
    for (const auto& entry : std::filesystem::directory_iterator(dir / "out")) {
        (void)entry;
        ++files;
    }
    CHECK(files == rows.size() + 1);
}

TEST_CASE("a device that is busy or missing", "[capture][v4l2][errors]")
{
    TempDir dir;
    const RunResult missing = runCaptureOnFakeDevice(kDevice, fixture("franck_yuyv.aamrec"), "",
                                                     {"--device", "/dev/video43", "--out", dir / "out"});
    CHECK(missing.exitCode == 1);
    CHECK_THAT(missing.err, Catch::Contains("/dev/video43: no such device"));
}

TEST_CASE("a full disk while recording keeps the complete frames and reports only them", "[capture][v4l2][errors]")
{
    TempDir dir;
    std::filesystem::create_directory(dir / "rec");
    // Room for the header and two 160x128 YUYV frame records (24 + 40960 bytes each), not three.
    const std::string room = std::to_string(32 + 2 * (24 + 40960) + 1000);
    const std::string recording = dir / "rec/r.aamrec";
    const RunResult r = runCaptureOnFakeDevice(
        kDevice, fixture("franck_yuyv.aamrec"), "", {"--device", kDevice, "--count", "10", "--record", recording},
        {{"AAM_FAKE_FULL_DISK_DIR", dir / "rec"}, {"AAM_FAKE_FULL_DISK_BYTES", room}});
    INFO(r.err);
    CHECK(r.exitCode == 1);
    CHECK_THAT(r.err, Catch::Contains("No space left on device (the recording keeps the 2 complete frames before it)"));
    CHECK_THAT(r.err, Catch::Contains("recorded 2 frames to " + recording));
    CHECK(r.out.empty());
    RecordingReader reader;
    REQUIRE(reader.open(recording).isOk());
    const auto served = fixtureFrames("franck_yuyv.aamrec");
    Frame frame;
    for (int i = 0; i < 2; ++i) {
        REQUIRE(reader.next(frame).isOk());
        CHECK(frame.payload == served[std::size_t(i)].payload);
    }
    CHECK(reader.next(frame).isEnd());
    CHECK(temporaries(dir / "rec").empty());
}

TEST_CASE("output paths are checked before the camera is opened", "[capture][v4l2][errors]")
{
    TempDir dir;
    // The camera does not exist either: the output's error must come first.
    RunResult r = runCaptureOnFakeDevice(kDevice, fixture("franck_yuyv.aamrec"), "",
                                         {"--device", "/dev/video43", "--out", dir / "no/such/out"});
    CHECK(r.exitCode == 1);
    CHECK_THAT(r.err, Catch::Contains("no/such/out: cannot create output folder: folder " + (dir / "no/such") +
                                      ": No such file or directory"));
    CHECK_THAT(r.err, !Catch::Contains("video43"));
    r = runCaptureOnFakeDevice(kDevice, fixture("franck_yuyv.aamrec"), "",
                               {"--device", "/dev/video43", "--record", dir / "no/such/r.aamrec"});
    CHECK(r.exitCode == 1);
    CHECK_THAT(r.err, Catch::Contains("r.aamrec: cannot create recording"));
    CHECK_THAT(r.err, !Catch::Contains("video43"));
    CHECK_THAT(r.err, !Catch::Contains("recorded"));
    r = runCaptureOnFakeDevice(kDevice, fixture("franck_yuyv.aamrec"), "",
                               {"--device", "/dev/video43", "--record", dir.path()});
    CHECK_THAT(r.err, Catch::Contains("is a folder; --record takes a file name"));
}
