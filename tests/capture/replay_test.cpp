// aam-capture end to end on the committed recordings of real franck frames: the PNGs it
// writes must match the photos they were made from (scaled to 160x128). Stated bounds, a
// couple of dB under the measured values: GREY is lossless; YUYV and NV12 lose only chroma
// resolution and rounding (>= 37 / 35 dB against the RGB source); MJPEG at quality 90 >= 34 dB;
// the luma of YUYV (--grey) >= 50 dB against the photo's grey.
#include "../output/fifo_reader.h"
#include "recording.h"
#include "test_util.h"

#include <catch2/catch.hpp>

#include <opencv2/imgproc.hpp>

#include <fstream>
#include <sys/stat.h>

using namespace aam::capture;
using namespace aam::capture::test;

namespace {

void replayMatchesSources(const std::string& name, const std::string& format, const char* extension, double minPsnr,
                          bool grey = false)
{
    TempDir dir;
    std::vector<std::string> args = {"--replay", fixture(name), "--out", dir / "out"};
    if (grey)
        args.push_back("--grey");
    const RunResult r = runCapture(args);
    INFO(r.err);
    REQUIRE(r.exitCode == 0);
    CHECK_THAT(r.err, Catch::Contains("saved 4 frames"));
    CHECK(r.out.empty());  // every message goes to stderr (docs/capture.md)
    const auto rows = readManifest(dir / "out");
    REQUIRE(rows.size() == 4);
    const auto sources = franckSources();
    for (std::size_t i = 0; i < rows.size(); ++i) {
        CHECK(rows[i].file == "frame_00000" + std::to_string(i) + "." + extension);
        CHECK(rows[i].sequence == i);
        CHECK(rows[i].format == format);
        CHECK(rows[i].width == 160);
        CHECK(rows[i].height == 128);
        const cv::Mat saved = readImage(dir / "out/" + rows[i].file);
        cv::Mat expected = sources[i];
        if (saved.channels() == 1)
            cv::cvtColor(sources[i], expected, cv::COLOR_RGB2GRAY);
        const double db = psnr(saved, expected);
        INFO(name << " frame " << i << ": PSNR " << db << " dB");
        CHECK(db >= minPsnr);
        // Another frame of the same video (27-28 dB: same face, same background) must score clearly
        // lower, so the comparison really tells frames apart.
        cv::Mat other = sources[(i + 2) % sources.size()];
        if (saved.channels() == 1)
            cv::cvtColor(other, other, cv::COLOR_RGB2GRAY);
        const double otherDb = psnr(saved, other);
        INFO("against another franck frame: " << otherDb << " dB");
        CHECK(db > otherDb + 6);
    }
    CHECK(temporaries(dir / "out").empty());
}

}  // namespace

TEST_CASE("replayed YUYV frames match the franck photos", "[capture][replay]")
{
    replayMatchesSources("franck_yuyv.aamrec", "YUYV", "png", 37);  // measured 39.3-39.6 dB
}

TEST_CASE("replayed NV12 frames match the franck photos", "[capture][replay]")
{
    replayMatchesSources("franck_nv12.aamrec", "NV12", "png", 35);  // measured 37.1-37.4 dB
}

TEST_CASE("replayed GREY frames equal the photos' luma", "[capture][replay]")
{
    replayMatchesSources("franck_grey.aamrec", "GREY", "png", 99);  // lossless: PSNR is infinite
}

TEST_CASE("replayed MJPEG frames are the camera's JPEGs and match the photos", "[capture][replay]")
{
    replayMatchesSources("franck_mjpeg.aamrec", "MJPG", "jpg", 34);  // measured 36.6-37.0 dB
}

TEST_CASE("aam-capture --grey saves the luma of colour frames", "[capture][replay]")
{
    replayMatchesSources("franck_yuyv.aamrec", "YUYV", "png", 50, true);  // measured 54.1-54.4 dB
}

TEST_CASE("aam-capture --count, --every and --record", "[capture][replay]")
{
    TempDir dir;
    const RunResult r = runCapture({"--replay", fixture("franck_yuyv.aamrec"), "--every", "2", "--count", "2", "--out",
                                    dir / "out", "--record", dir / "again.aamrec"});
    INFO(r.err);
    REQUIRE(r.exitCode == 0);
    const auto rows = readManifest(dir / "out");
    REQUIRE(rows.size() == 2);
    CHECK(rows[0].sequence == 0);
    CHECK(rows[1].sequence == 2);
    // Every received frame is recorded: 0, 1, 2 (the loop stops once frame 2 is saved).
    RecordingReader reader;
    REQUIRE(reader.open(dir / "again.aamrec").isOk());
    Frame frame;
    int frames = 0;
    while (reader.next(frame).isOk())
        ++frames;
    CHECK(frames == 3);
}

TEST_CASE("aam-capture --record alone copies a recording frame for frame", "[capture][replay]")
{
    TempDir dir;
    const RunResult r = runCapture({"--replay", fixture("franck_nv12.aamrec"), "--record", dir / "copy.aamrec"});
    INFO(r.err);
    REQUIRE(r.exitCode == 0);
    CHECK(readBytes(dir / "copy.aamrec") == readBytes(fixture("franck_nv12.aamrec")));
    // What the recording costs, when it starts (after the first frame interval) and at the end.
    CHECK_THAT(r.err, Catch::Contains("copy.aamrec: ") && Catch::Contains(" MB a frame, ") &&
                          Catch::Contains(" GB an hour at the source's rate\n"));
    CHECK_THAT(r.err, Catch::Contains(" frames to ") && Catch::Contains("copy.aamrec (") && Catch::Contains(" MB/s, "));
}

TEST_CASE("aam-capture --realtime replays with the recorded timing", "[capture][replay]")
{
    TempDir dir;
    const auto start = std::chrono::steady_clock::now();
    const RunResult r = runCapture({"--replay", fixture("franck_grey.aamrec"), "--realtime", "--out", dir.path()});
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    REQUIRE(r.exitCode == 0);
    CHECK(seconds >= 0.095);  // three 33.3 ms gaps between four frames
}

TEST_CASE("aam-capture --replay-raw imports a v4l2-ctl dump", "[capture][replay]")
{
    TempDir dir;
    RecordingReader reader;
    REQUIRE(reader.open(fixture("franck_yuyv.aamrec")).isOk());
    std::vector<std::uint8_t> dump;
    Frame frame;
    while (reader.next(frame).isOk())
        dump.insert(dump.end(), frame.payload.begin(), frame.payload.end());
    writeBytes(dir / "dump.yuyv", dump);
    const RunResult r = runCapture({"--replay-raw", dir / "dump.yuyv", "--format", "yuyv", "--width", "160", "--height",
                                    "128", "--out", dir / "out"});
    INFO(r.err);
    REQUIRE(r.exitCode == 0);
    const auto rows = readManifest(dir / "out");
    REQUIRE(rows.size() == 4);
    CHECK(psnr(readImage(dir / "out/" + rows[3].file), franckSources()[3]) >= 32);
    const RunResult noFormat = runCapture({"--replay-raw", dir / "dump.yuyv", "--out", dir / "out2"});
    CHECK(noFormat.exitCode == 1);
    CHECK_THAT(noFormat.err, Catch::Contains("give --format, --width and --height"));
}

TEST_CASE("a truncated recording: error names frame and offset, earlier frames are saved", "[capture][replay][errors]")
{
    TempDir dir;
    auto bytes = readBytes(fixture("franck_yuyv.aamrec"));
    bytes.resize(bytes.size() - 100);
    writeBytes(dir / "cut.aamrec", bytes);
    const RunResult r = runCapture({"--replay", dir / "cut.aamrec", "--out", dir / "out", "--record", dir / "kept.aamrec"});
    CHECK(r.exitCode == 1);
    CHECK_THAT(r.err, Catch::Contains("cut.aamrec: frame 3 at offset " + std::to_string(32 + 3 * (24 + 40960)) +
                                      ": truncated payload"));
    const auto rows = readManifest(dir / "out");
    REQUIRE(rows.size() == 3);
    for (std::size_t i = 0; i < 3; ++i)
        CHECK(psnr(readImage(dir / "out/" + rows[i].file), franckSources()[i]) >= 32);
    CHECK(temporaries(dir / "out").empty());
    // The recording of what arrived is finished, not discarded.
    RecordingReader reader;
    REQUIRE(reader.open(dir / "kept.aamrec").isOk());
    Frame frame;
    int frames = 0;
    while (reader.next(frame).isOk())
        ++frames;
    CHECK(frames == 3);
}

TEST_CASE("bad command lines and inputs fail clearly", "[capture][replay][errors]")
{
    TempDir dir;
    SECTION("unknown format")
    {
        const RunResult r = runCapture({"--device", "/dev/video0", "--format", "rgb48", "--out", dir.path()});
        CHECK(r.exitCode == 1);
        CHECK_THAT(r.err, Catch::Contains("unknown format 'rgb48'"));
    }
    SECTION("missing device")
    {
        const RunResult r = runCapture({"--device", "/dev/video63", "--count", "1", "--out", dir.path()});
        CHECK(r.exitCode == 1);
        CHECK_THAT(r.err, Catch::Contains("/dev/video63: no such device"));
    }
    SECTION("a file that is not a device")
    {
        std::ofstream(dir / "notadevice") << "x";
        const RunResult r = runCapture({"--device", dir / "notadevice", "--out", dir / "out"});
        CHECK(r.exitCode == 1);
        CHECK_THAT(r.err, Catch::Contains("notadevice: not a V4L2 device"));
    }
    SECTION("missing recording")
    {
        const RunResult r = runCapture({"--replay", dir / "none.aamrec", "--out", dir / "out"});
        CHECK(r.exitCode == 1);
        CHECK_THAT(r.err, Catch::Contains("none.aamrec: cannot open recording: No such file"));
    }
    SECTION("not a recording")
    {
        std::ofstream(dir / "text.aamrec") << "hello, this is not a recording at all........";
        const RunResult r = runCapture({"--replay", dir / "text.aamrec", "--out", dir / "out"});
        CHECK(r.exitCode == 1);
        CHECK_THAT(r.err, Catch::Contains("not an aam-capture recording"));
    }
    SECTION("unwritable output folder")
    {
        std::ofstream(dir / "file") << "x";
        const RunResult r = runCapture({"--replay", fixture("franck_grey.aamrec"), "--out", dir / "file/out"});
        CHECK(r.exitCode == 1);
        CHECK_THAT(r.err, Catch::Contains("file/out: cannot create output folder"));
    }
    SECTION("unwritable recording")
    {
        const RunResult r = runCapture({"--replay", fixture("franck_grey.aamrec"), "--record", dir / "no/such/r.aamrec"});
        CHECK(r.exitCode == 1);
        CHECK_THAT(r.err, Catch::Contains("r.aamrec: cannot create recording"));
    }
    SECTION("nothing to do")
    {
        const RunResult r = runCapture({"--replay", fixture("franck_grey.aamrec")});
        CHECK(r.exitCode == 1);
        CHECK_THAT(r.err, Catch::Contains("nothing to do"));
    }
    SECTION("two sources")
    {
        const RunResult r = runCapture({"--replay", fixture("franck_grey.aamrec"), "--device", "/dev/video0"});
        CHECK(r.exitCode != 0);
        CHECK_THAT(r.err, Catch::Contains("excludes"));
    }
}

TEST_CASE("the leftover of a killed recording replays its complete frames", "[capture][replay]")
{
    TempDir dir;
    // What SIGKILL during `--record s.aamrec` leaves: the hidden temporary, its last frame cut.
    auto bytes = readBytes(fixture("franck_yuyv.aamrec"));
    bytes.resize(32 + 2 * (24 + 40960) + 24 + 1000);
    const std::string leftover = dir / ".s.aamrec.tmp-4242";
    writeBytes(leftover, bytes);

    RunResult r = runCapture({"--replay", dir / "s.aamrec", "--out", dir / "out"});
    CHECK(r.exitCode == 1);
    CHECK_THAT(r.err, Catch::Contains("s.aamrec: cannot open recording: No such file or directory (a recording "
                                      "stopped before it finished, e.g. by SIGKILL, is left as " + leftover));
    r = runCapture({"--replay", leftover, "--out", dir / "out"});
    INFO(r.err);
    CHECK(r.exitCode == 0);
    CHECK_THAT(r.err, Catch::Contains("ends inside frame 2 at offset 82000"));
    CHECK(readManifest(dir / "out").size() == 2);

    // A folder is not a recording (it used to be read as a header of 0 bytes).
    r = runCapture({"--replay", dir.path(), "--out", dir / "out2"});
    CHECK(r.exitCode == 1);
    CHECK_THAT(r.err, Catch::Contains(dir.path() + ": is a folder, not a recording"));
}

TEST_CASE("a recording through a symlink keeps the link, into a FIFO keeps the FIFO", "[capture][replay]")
{
    TempDir dir;
    const std::string real = dir / "real.aamrec", link = dir / "link.aamrec", fifo = dir / "pipe.aamrec";
    std::ofstream(real) << "old";
    std::filesystem::create_symlink("real.aamrec", link);
    RunResult r = runCapture({"--replay", fixture("franck_grey.aamrec"), "--record", link});
    INFO(r.err);
    REQUIRE(r.exitCode == 0);
    CHECK(std::filesystem::is_symlink(link));
    CHECK(readBytes(real) == readBytes(fixture("franck_grey.aamrec")));  // the same frames, re-recorded

    REQUIRE(::mkfifo(fifo.c_str(), 0600) == 0);
    aam::test::FifoReader reader(fifo);
    r = runCapture({"--replay", fixture("franck_grey.aamrec"), "--record", fifo});
    const auto& received = reader.finish();
    CHECK(r.exitCode == 0);
    CHECK(std::filesystem::is_fifo(fifo));
    CHECK(received == readBytes(fixture("franck_grey.aamrec")));

    // /dev/stdout when stdout is a pipe: a link to "pipe:[N]", written through.
    const RunResult piped = run("/bin/sh", {"-c", std::string(AAM_CAPTURE_PROGRAM) + " --replay " +
                                                      fixture("franck_grey.aamrec") + " --record /dev/stdout | wc -c"});
    CHECK(piped.exitCode == 0);
    CHECK(std::stoul(piped.out) == readBytes(fixture("franck_grey.aamrec")).size());
}
