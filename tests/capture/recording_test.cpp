// The recording format: round trips, the committed fixtures, and every kind of damage a file
// can have, each reported with the frame index and offset while the frames before it stay usable.
#include "recording.h"
#include "replay_source.h"
#include "test_util.h"

#include <catch2/catch.hpp>

#include <cstring>

using namespace aam::capture;
using namespace aam::capture::test;

namespace {

std::vector<Frame> readAll(const std::string& path, Status& last, FrameFormat* format = nullptr)
{
    RecordingReader reader;
    std::vector<Frame> frames;
    last = reader.open(path);
    if (format)
        *format = reader.format();
    Frame frame;
    while (last.isOk() && (last = reader.next(frame)).isOk())
        frames.push_back(frame);
    return frames;
}

constexpr std::size_t kHeader = recording::kHeaderBytes, kFrameHeader = recording::kFrameHeaderBytes;

}  // namespace

TEST_CASE("the committed fixtures hold four franck frames each", "[capture][recording]")
{
    const struct {
        const char* name;
        std::uint32_t fourcc;
    } fixtures[] = {{"franck_yuyv.aamrec", kFourccYuyv}, {"franck_grey.aamrec", kFourccGrey},
                    {"franck_nv12.aamrec", kFourccNv12}, {"franck_mjpeg.aamrec", kFourccMjpeg}};
    for (const auto& f : fixtures) {
        INFO(f.name);
        Status last;
        FrameFormat format;
        const auto frames = readAll(fixture(f.name), last, &format);
        CHECK(last.isEnd());
        CHECK(frames.size() == 4);
        CHECK(format.fourcc == f.fourcc);
        CHECK(format.width == 160);
        CHECK(format.height == 128);
        for (std::size_t i = 0; i < frames.size(); ++i) {
            CHECK(frames[i].sequence == i);
            CHECK(frames[i].timestampNs == 1000000000ull + i * 33333333ull);
        }
    }
}

TEST_CASE("a recording written and read back is identical, MJPEG sizes vary", "[capture][recording]")
{
    TempDir dir;
    Status last;
    FrameFormat format;
    const auto original = readAll(fixture("franck_mjpeg.aamrec"), last, &format);
    REQUIRE(original.size() == 4);
    CHECK(original[0].payload.size() != original[1].payload.size());
    RecordingWriter writer;
    REQUIRE(writer.create(dir / "copy.aamrec", format).isOk());
    for (const Frame& f : original)
        REQUIRE(writer.append(f).isOk());
    CHECK(temporaries(dir.path()).size() == 1);  // written under a temporary name until finished
    REQUIRE(writer.finish().isOk());
    CHECK(temporaries(dir.path()).empty());
    CHECK(readBytes(dir / "copy.aamrec") == readBytes(fixture("franck_mjpeg.aamrec")));
}

TEST_CASE("a writer destroyed before finish leaves nothing behind", "[capture][recording]")
{
    TempDir dir;
    {
        RecordingWriter writer;
        REQUIRE(writer.create(dir / "gone.aamrec", {kFourccGrey, 4, 2, 4}).isOk());
    }
    CHECK(std::filesystem::is_empty(dir.path()));
}

TEST_CASE("the writer refuses payloads that do not fit the format", "[capture][recording]")
{
    TempDir dir;
    RecordingWriter writer;
    REQUIRE(writer.create(dir / "r.aamrec", {kFourccGrey, 4, 2, 4}).isOk());
    Frame frame;
    frame.payload.assign(7, 0);
    const Status s = writer.append(frame);
    REQUIRE(s.isError());
    CHECK_THAT(s.message(), Catch::Contains("7 bytes") && Catch::Contains("8 bytes"));
}

TEST_CASE("a recording truncated anywhere keeps every complete frame before the cut", "[capture][recording]")
{
    TempDir dir;
    const auto bytes = readBytes(fixture("franck_yuyv.aamrec"));
    const std::size_t frameBytes = kFrameHeader + 160 * 128 * 2;
    REQUIRE(bytes.size() == kHeader + 4 * frameBytes);
    // Cut inside frame 2's header, inside its payload, and one byte short of the end.
    const struct {
        std::size_t cut;
        std::size_t goodFrames;
        const char* problem;
    } cuts[] = {{kHeader + 2 * frameBytes + 10, 2, "truncated frame header (10 of 24 bytes)"},
                {kHeader + 2 * frameBytes + kFrameHeader + 1000, 2, "truncated payload (1000 of 40960 bytes)"},
                {bytes.size() - 1, 3, "truncated payload (40959 of 40960 bytes)"}};
    for (const auto& c : cuts) {
        INFO("cut at " << c.cut);
        writeBytes(dir / "cut.aamrec", {bytes.begin(), bytes.begin() + std::ptrdiff_t(c.cut)});
        Status last;
        const auto frames = readAll(dir / "cut.aamrec", last);
        CHECK(frames.size() == c.goodFrames);
        REQUIRE(last.isError());
        const std::string offset = std::to_string(kHeader + c.goodFrames * frameBytes);
        CHECK_THAT(last.message(), Catch::Contains("cut.aamrec: frame " + std::to_string(c.goodFrames) + " at offset " +
                                                   offset + ": " + c.problem));
    }
}

TEST_CASE("corrupt recordings are refused with the frame and offset", "[capture][recording]")
{
    TempDir dir;
    const auto bytes = readBytes(fixture("franck_grey.aamrec"));
    const std::size_t frameBytes = kFrameHeader + 160 * 128;
    auto damaged = [&](std::size_t at, std::uint8_t value) {
        auto copy = bytes;
        copy[at] = value;
        writeBytes(dir / "bad.aamrec", copy);
        Status last;
        const auto frames = readAll(dir / "bad.aamrec", last);
        return std::make_pair(frames.size(), last);
    };
    SECTION("a flipped payload byte fails the CRC")
    {
        const auto [good, s] = damaged(kHeader + frameBytes + kFrameHeader + 500, bytes[kHeader + frameBytes + kFrameHeader + 500] ^ 1);
        CHECK(good == 1);
        CHECK_THAT(s.message(), Catch::Contains("frame 1 at offset " + std::to_string(kHeader + frameBytes)) &&
                                    Catch::Contains("CRC-32 mismatch"));
    }
    SECTION("a broken frame marker")
    {
        const auto [good, s] = damaged(kHeader + 3 * frameBytes, 'X');
        CHECK(good == 3);
        CHECK_THAT(s.message(), Catch::Contains("frame 3") && Catch::Contains("bad frame marker"));
    }
    SECTION("a payload size larger than any frame")
    {
        const auto [good, s] = damaged(kHeader + 16 + 3, 0x7f);
        CHECK(good == 0);
        CHECK_THAT(s.message(), Catch::Contains("frame 0 at offset 32: payload size") && Catch::Contains("impossible"));
    }
    SECTION("not a recording at all")
    {
        const auto [good, s] = damaged(1, 'X');
        CHECK(good == 0);
        CHECK_THAT(s.message(), Catch::Contains("not an aam-capture recording"));
    }
    SECTION("a future version")
    {
        const auto [good, s] = damaged(8, 9);
        CHECK_THAT(s.message(), Catch::Contains("version 9 is not supported"));
    }
    SECTION("an unknown pixel format in the header")
    {
        const auto [good, s] = damaged(12, 'Q');
        CHECK_THAT(s.message(), Catch::Contains("unsupported pixel format QREY"));
    }
    SECTION("an impossible frame size in the header")
    {
        const auto [good, s] = damaged(16 + 3, 0x10);
        CHECK_THAT(s.message(), Catch::Contains("out of range"));
    }
    SECTION("a header cut short")
    {
        writeBytes(dir / "bad.aamrec", {bytes.begin(), bytes.begin() + 20});
        Status last;
        readAll(dir / "bad.aamrec", last);
        CHECK_THAT(last.message(), Catch::Contains("truncated header (20 of 32 bytes"));
    }
}

TEST_CASE("a missing recording names the file", "[capture][recording]")
{
    Status last;
    readAll("/nonexistent/x.aamrec", last);
    CHECK_THAT(last.message(), Catch::Contains("/nonexistent/x.aamrec: cannot open recording"));
}

TEST_CASE("raw dumps as v4l2-ctl writes them replay frame by frame", "[capture][recording]")
{
    TempDir dir;
    for (const char* name : {"franck_yuyv.aamrec", "franck_mjpeg.aamrec"}) {
        INFO(name);
        Status last;
        FrameFormat format;
        const auto frames = readAll(fixture(name), last, &format);
        std::vector<std::uint8_t> dump;
        for (const Frame& f : frames)
            dump.insert(dump.end(), f.payload.begin(), f.payload.end());
        writeBytes(dir / "dump.raw", dump);
        std::unique_ptr<FrameSource> source;
        REQUIRE(openRawDump(dir / "dump.raw", {format.fourcc, format.width, format.height, 0}, 25, source).isOk());
        Frame frame;
        for (std::size_t i = 0; i < frames.size(); ++i) {
            REQUIRE(source->next(frame).isOk());
            CHECK(frame.payload == frames[i].payload);
            CHECK(frame.sequence == i);
            CHECK(frame.timestampNs == i * 40000000ull);
        }
        CHECK(source->next(frame).isEnd());

        // Cut the last frame short: the three before it are still delivered.
        dump.resize(dump.size() - frames.back().payload.size() / 2);
        writeBytes(dir / "dump.raw", dump);
        REQUIRE(openRawDump(dir / "dump.raw", {format.fourcc, format.width, format.height, 0}, 25, source).isOk());
        for (int i = 0; i < 3; ++i)
            REQUIRE(source->next(frame).isOk());
        const Status s = source->next(frame);
        REQUIRE(s.isError());
        CHECK_THAT(s.message(), Catch::Contains("frame 3 at offset") && Catch::Contains("truncated"));
    }
}

TEST_CASE("every cut of a recording keeps exactly the complete frames before it", "[capture][recording]")
{
    TempDir dir;
    const auto bytes = readBytes(fixture("franck_grey.aamrec"));
    const std::size_t frameBytes = kFrameHeader + 160 * 128;
    for (std::size_t cut = kHeader; cut < bytes.size(); cut += 397) {
        INFO("cut at " << cut);
        writeBytes(dir / "cut.aamrec", {bytes.begin(), bytes.begin() + std::ptrdiff_t(cut)});
        Status last;
        const auto frames = readAll(dir / "cut.aamrec", last);
        const std::size_t complete = (cut - kHeader) / frameBytes;
        CHECK(frames.size() == complete);
        if ((cut - kHeader) % frameBytes == 0) {
            CHECK(last.isEnd());  // a cut between frames is a shorter, valid recording
        } else {
            REQUIRE(last.isError());
            CHECK_THAT(last.message(), Catch::Contains("frame " + std::to_string(complete) + " at offset " +
                                                       std::to_string(kHeader + complete * frameBytes)));
        }
    }
}

TEST_CASE("raw MJPEG dumps are cut at each image's own end, not a thumbnail's", "[capture][recording]")
{
    TempDir dir;
    Status last;
    FrameFormat format;
    const auto frames = readAll(fixture("franck_mjpeg.aamrec"), last, &format);
    REQUIRE(frames.size() == 4);
    // An APP1 segment right after start-of-image holding a tiny "thumbnail" with its own
    // SOI/EOI markers, as EXIF cameras write.
    const std::uint8_t app1[] = {0xff, 0xd8, 0xff, 0xe1, 0x00, 0x0a, 'E', 'x', 'i', 'f', 0xff, 0xd8, 0xff, 0xd9};
    std::vector<std::uint8_t> withThumbnail(frames[1].payload.size() - 2 + sizeof app1);
    std::memcpy(withThumbnail.data(), app1, sizeof app1);
    std::memcpy(withThumbnail.data() + sizeof app1, frames[1].payload.data() + 2, frames[1].payload.size() - 2);
    std::vector<std::uint8_t> dump = frames[0].payload;
    dump.insert(dump.end(), withThumbnail.begin(), withThumbnail.end());
    dump.insert(dump.end(), frames[2].payload.begin(), frames[2].payload.end());
    writeBytes(dir / "dump.mjpeg", dump);
    std::unique_ptr<FrameSource> source;
    REQUIRE(openRawDump(dir / "dump.mjpeg", {kFourccMjpeg, 160, 128, 0}, 30, source).isOk());
    Frame frame;
    REQUIRE(source->next(frame).isOk());
    CHECK(frame.payload == frames[0].payload);
    REQUIRE(source->next(frame).isOk());
    CHECK(frame.payload == withThumbnail);
    REQUIRE(source->next(frame).isOk());
    CHECK(frame.payload == frames[2].payload);
    CHECK(source->next(frame).isEnd());
}

// A recording stores no rate, but every frame's timestamp: the replay source gives the rate of
// the fixtures' timestamps (33.333 ms apart) and still returns every frame, the read-ahead ones
// first, in order.
TEST_CASE("a recording's frame rate comes from its timestamps", "[capture][recording]")
{
    for (const char* name : {"franck_yuyv.aamrec", "franck_mjpeg.aamrec"}) {
        std::unique_ptr<FrameSource> source;
        REQUIRE(openRecording(fixture(name), ReplayPace::Fast, source).isOk());
        CHECK(source->frameRate() == 30.0);
        REQUIRE(source->start().isOk());
        Status last;
        const std::vector<Frame> direct = readAll(fixture(name), last);
        Frame frame;
        for (const Frame& expected : direct) {
            REQUIRE(source->next(frame).isOk());
            CHECK(frame.sequence == expected.sequence);
            CHECK(frame.timestampNs == expected.timestampNs);
            CHECK(frame.payload == expected.payload);
        }
        CHECK(source->next(frame).isEnd());
    }
    // The median interval, snapped to a common rate within 1%; nothing from one frame or from
    // timestamps that do not increase.
    const std::uint64_t ntsc[] = {0, 33366666, 66733333, 100100000, 150000000, 166833333};
    CHECK(rateFromTimestamps(ntsc, 6) == Approx(30000.0 / 1001));
    const std::uint64_t odd[] = {0, 70000000, 140000000};
    CHECK(rateFromTimestamps(odd, 3) == Approx(1e9 / 70000000));
    CHECK(rateFromTimestamps(ntsc, 1) == 0);
    const std::uint64_t backwards[] = {100, 50};
    CHECK(rateFromTimestamps(backwards, 2) == 0);
}
