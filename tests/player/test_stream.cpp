// The avatar stream around aam-play (tools/stream/, docs/avatar-stream.md): stream files written
// by the sink and read back, aam-play --stream-file rendering them (and refusing corrupted,
// truncated and foreign ones), the UDP source refusing bad packets, and a loopback call: real
// parameters sent over UDP on 127.0.0.1 to `aam-play --input stream:PORT`. The parameters are
// the bundled man's (tests/player/data/cootes-photos.params), the model the committed fixture
// exported from the same training.
#include "aamrt/avatar_stream.h"
#include "aamrt/crc32.h"
#include "aamrt/renderer.h"
#include "avatar_stream_io.h"
#include "osc_packets.h"
#include "param_sequence.h"
#include "synthetic_model.h"
#include "test_helpers.h"

#include <catch2/catch.hpp>

#include <arpa/inet.h>
#include <chrono>
#include <csignal>
#include <cstring>
#include <fcntl.h>
#include <netinet/in.h>
#include <set>
#include <spawn.h>
#include <string>
#include <sys/socket.h>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>
#include <vector>

extern char** environ;

namespace {

using aam::player::test::TempDir;
using aam::player::test::readBytes;
using aam::player::test::readText;

const std::string kColour = std::string(AAM_RUNTIME_FIXTURES) + "/cootes-colour-dense.aamq";
const std::string kGrey = std::string(AAM_RUNTIME_FIXTURES) + "/cootes-grey.aamq";
const std::string kPlay = std::string(AAM_BINARY_DIR) + "/tools/aam-play";

struct Loaded {
    explicit Loaded(const std::string& path) : bytes(aamtest::readFile(path.c_str()))
    {
        REQUIRE(model.load(bytes.data.get(), bytes.size) == aamrt::Status::Ok);
        for (int i = 0; i < model.modeCount(); ++i)
            sd.push_back(model.modeSd(i));
        arena = std::make_unique<aamtest::AlignedBytes>(std::vector<std::uint8_t>(aamrt::arenaBytes(model)));
        REQUIRE(renderer.init(model, arena->data.get(), arena->size) == aamrt::Status::Ok);
    }
    aamtest::AlignedBytes bytes;
    aamrt::Model model;
    std::vector<float> sd;
    std::unique_ptr<aamtest::AlignedBytes> arena;
    aamrt::Renderer renderer;
};

std::vector<aam::stream::ParamFrame> sequence(int modes, int steps)
{
    std::vector<aam::stream::ParamFrame> frames;
    std::string error;
    REQUIRE(aam::stream::readParamSequence(AAM_STREAM_SEQUENCE, modes, frames, error));
    return aam::stream::interpolateSequence(frames, steps);
}

aamrt::StreamSettings settingsFor(const Loaded& f, int frames_per_packet = 1)
{
    aamrt::StreamSettings s;
    s.model_id = aamrt::modelFingerprint(f.model);
    s.mode_count = f.model.modeCount();
    s.frame_width = 640;
    s.frame_height = 480;
    s.q = 0.05f;
    s.key_interval = 10;
    s.frames_per_packet = frames_per_packet;
    return s;
}

void writeStreamFile(const Loaded& f, const std::string& path, const std::vector<aam::stream::ParamFrame>& frames,
                     int frames_per_packet = 1, int packet_version = aamrt::stream::kVersion)
{
    aamrt::host::AvatarStreamSink sink;
    INFO(sink.error());
    aamrt::StreamSettings settings = settingsFor(f, frames_per_packet);
    settings.packet_version = packet_version;
    REQUIRE(sink.openFile(path.c_str(), settings, f.sd.data()));
    for (const auto& frame : frames)
        REQUIRE(sink.send(frame.c.data(), int(frame.c.size()), frame.pose));
    REQUIRE(sink.close());
}

struct Run {
    int exit_code;
    std::string err;
};

Run play(const std::string& args, const TempDir& dir)
{
    const std::string err = dir.file("stderr.txt");
    const int status = std::system((kPlay + " " + args + " 2> " + err).c_str());
    return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, readText(err)};
}

// The frames' bytes a receiver renders for the decoded stream: each frame's c and the sender's
// pose mapped onto a width x height display (--stream-pose map).
std::vector<std::vector<std::uint8_t>> expectedFrames(Loaded& f, aamrt::host::StreamFileReader& reader, int width,
                                                      int height)
{
    std::vector<std::vector<std::uint8_t>> frames;
    reader.rewind();
    aamrt::StreamFrame sent;
    while (reader.next(&sent)) {
        std::vector<std::uint8_t> pixels(std::size_t(width) * height * 3);
        const aamrt::Pose pose = aamrt::host::mapPoseToDisplay(sent.pose, 640, 480, width, height);
        REQUIRE(f.renderer.render(sent.c, f.model.modeCount(), pose,
                                  {pixels.data(), width, height, width * 3, aamrt::PixelFormat::Rgb888},
                                  {0, 0, 0}) == aamrt::Status::Ok);
        frames.push_back(std::move(pixels));
    }
    return frames;
}

std::vector<std::vector<std::uint8_t>> splitFrames(const std::vector<std::uint8_t>& raw, std::size_t frame_bytes)
{
    std::vector<std::vector<std::uint8_t>> frames;
    for (std::size_t at = 0; at + frame_bytes <= raw.size(); at += frame_bytes)
        frames.emplace_back(raw.begin() + std::ptrdiff_t(at), raw.begin() + std::ptrdiff_t(at + frame_bytes));
    CHECK(raw.size() % frame_bytes == 0);
    return frames;
}

int freeUdpPort()
{
    const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    REQUIRE(::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0);
    socklen_t n = sizeof a;
    getsockname(fd, reinterpret_cast<sockaddr*>(&a), &n);
    ::close(fd);
    return ntohs(a.sin_port);
}

}  // namespace

TEST_CASE("stream file: the sink writes it atomically, the reader gives back the decoded frames", "[stream]")
{
    Loaded f(kColour);
    const auto frames = sequence(f.model.modeCount(), 3);
    TempDir dir;
    for (int bundle : {1, 4}) {
        const std::string path = dir.file("talk.aams");
        writeStreamFile(f, path, frames, bundle);
        aamrt::host::StreamFileReader reader;
        INFO(reader.error());
        REQUIRE(reader.open(path.c_str(), f.model));
        REQUIRE(reader.frameCount() == int(frames.size()));
        CHECK(reader.settings().frames_per_packet == bundle);
        aamrt::StreamFrame got;
        for (int i = 0; i < reader.frameCount(); ++i) {
            REQUIRE(reader.next(&got));
            for (int j = 0; j < f.model.modeCount(); ++j)
                REQUIRE(std::fabs(got.c[j] - frames[std::size_t(i)].c[std::size_t(j)]) <=
                        0.5f * reader.decoder().step(j) * 1.0001f);
        }
        CHECK_FALSE(reader.next(&got));
        // Header, then u16 length + packet each, then the end record: the whole file accounted for.
        const auto bytes = readBytes(path);
        std::size_t at = aamrt::stream::kFileHeaderBytes, packets = 0;
        while (at + 2 <= bytes.size() && (bytes[at] | bytes[at + 1] << 8) != 0) {
            at += 2 + (bytes[at] | bytes[at + 1] << 8);
            ++packets;
        }
        CHECK(at + aamrt::stream::kEndRecordBytes == bytes.size());
        CHECK(packets == (frames.size() + bundle - 1) / bundle);
    }
    // A write that fails leaves the earlier file as it was.
    const auto before = readBytes(dir.file("talk.aams"));
    {
        aamrt::host::AvatarStreamSink sink;
        REQUIRE(sink.openFile(dir.file("talk.aams").c_str(), settingsFor(f), f.sd.data()));
        REQUIRE(sink.send(frames[0].c.data(), int(frames[0].c.size()), frames[0].pose));
    }  // destroyed without close(): abandoned
    CHECK(readBytes(dir.file("talk.aams")) == before);
}

TEST_CASE("aam-play --stream-file renders every frame of the stream", "[stream]")
{
    Loaded f(kColour);
    const auto frames = sequence(f.model.modeCount(), 2);
    TempDir dir;
    const std::string stream = dir.file("talk.aams");
    writeStreamFile(f, stream, frames, 3);
    aamrt::host::StreamFileReader reader;
    REQUIRE(reader.open(stream.c_str(), f.model));

    Run r = play("--model " + kColour + " --stream-file " + stream + " --size 160x120 --stream-pose map --raw -o " +
                     dir.file("out.rgb"),
                 dir);
    INFO(r.err);
    REQUIRE(r.exit_code == 0);
    CHECK(r.err.find(std::to_string(frames.size()) + " frames 160x120 rgb888") != std::string::npos);
    const auto got = splitFrames(readBytes(dir.file("out.rgb")), 160 * 120 * 3);
    const auto want = expectedFrames(f, reader, 160, 120);
    REQUIRE(got.size() == want.size());
    for (std::size_t i = 0; i < got.size(); ++i)
        REQUIRE(got[i] == want[i]);

    // Y4M at the stream's frame rate.
    r = play("--model " + kColour + " --stream-file " + stream + " --size 160x120 -o " + dir.file("out.y4m"), dir);
    REQUIRE(r.exit_code == 0);
    const std::string y4m = readText(dir.file("out.y4m"));
    CHECK(y4m.rfind("YUV4MPEG2 W160 H120 F25:1", 0) == 0);
    std::size_t count = 0;
    for (std::size_t at = 0; (at = y4m.find("FRAME\n", at)) != std::string::npos; ++at)
        ++count;
    CHECK(count == frames.size());

    // --stream-pose fill: the face fills the frame as with every other input, whatever the pose.
    r = play("--model " + kColour + " --stream-file " + stream + " --size 160x120 --stream-pose fill --raw -o " +
                 dir.file("fill.rgb"),
             dir);
    REQUIRE(r.exit_code == 0);
    const auto filled = splitFrames(readBytes(dir.file("fill.rgb")), 160 * 120 * 3);
    std::vector<std::uint8_t> pixels(160 * 120 * 3);
    aamrt::StreamFrame frame5;
    reader.rewind();
    for (int i = 0; i <= 5; ++i)
        REQUIRE(reader.next(&frame5));
    REQUIRE(f.renderer.render(frame5.c, f.model.modeCount(), aamrt::defaultPose(f.model, 160, 120), {pixels.data(), 160, 120, 480, aamrt::PixelFormat::Rgb888},
                              {0, 0, 0}) == aamrt::Status::Ok);
    CHECK(filled.at(5) == pixels);

    // By default a frame smaller than the sender's (640x480) shows the face filling it; one as
    // large as the sender's maps the pose.
    r = play("--model " + kColour + " --stream-file " + stream + " --size 160x120 --raw -o " + dir.file("auto.rgb"),
             dir);
    REQUIRE(r.exit_code == 0);
    CHECK(splitFrames(readBytes(dir.file("auto.rgb")), 160 * 120 * 3) == filled);
    r = play("--model " + kColour + " --stream-file " + stream + " --size 640x480 --raw -o " + dir.file("big.rgb"), dir);
    REQUIRE(r.exit_code == 0);
    const auto big = splitFrames(readBytes(dir.file("big.rgb")), 640 * 480 * 3);
    REQUIRE(big.size() == frames.size());
    CHECK(big.at(5) == expectedFrames(f, reader, 640, 480).at(5));
}

TEST_CASE("aam-play --stream-file refuses a corrupted, truncated or foreign stream, naming file and offset",
          "[stream]")
{
    Loaded f(kColour);
    const auto frames = sequence(f.model.modeCount(), 1);
    TempDir dir;
    const std::string stream = dir.file("talk.aams");
    writeStreamFile(f, stream, frames);
    const auto bytes = readBytes(stream);
    const std::string out = dir.file("out.y4m");
    aam::player::test::writeText(out, "earlier output");
    auto tryFile = [&](const std::vector<std::uint8_t>& content, const std::string& model) {
        const std::string path = dir.file("bad.aams");
        std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char*>(content.data()),
                                                    std::streamsize(content.size()));
        return play("--model " + model + " --stream-file " + path + " --size 64x48 -o " + out, dir);
    };

    // A flipped bit in the fourth packet: the offset is that packet's.
    std::size_t at = aamrt::stream::kFileHeaderBytes;
    for (int i = 0; i < 3; ++i)
        at += 2 + (bytes[at] | bytes[at + 1] << 8);
    auto corrupted = bytes;
    corrupted[at + 4] ^= 0x20;
    Run r = tryFile(corrupted, kColour);
    CHECK(r.exit_code == 1);
    CHECK(r.err.find("bad.aams: offset " + std::to_string(at) + ": packet 3 refused (CRC mismatch") !=
          std::string::npos);

    auto truncated = bytes;
    truncated.resize(bytes.size() - 3);
    r = tryFile(truncated, kColour);
    CHECK(r.exit_code == 1);
    CHECK(r.err.find("bad.aams: truncated at offset") != std::string::npos);

    r = tryFile(std::vector<std::uint8_t>(bytes.begin(), bytes.begin() + 20), kColour);
    CHECK(r.exit_code == 1);
    CHECK(r.err.find("bad.aams: offset 0: too short for an avatar stream header") != std::string::npos);

    r = tryFile(bytes, kGrey);
    CHECK(r.exit_code == 1);
    char expected[96];
    std::snprintf(expected, sizeof expected, "bad.aams: offset 0: stream is for model %08x",
                  unsigned(aamrt::modelFingerprint(f.model)));
    CHECK(r.err.find(expected) != std::string::npos);

    const std::string numbers = "0 1 2 3 4 5 6 7 8 9 10\n0 1 2 3 4 5 6 7 8 9 10\n";
    auto text = std::vector<std::uint8_t>(numbers.begin(), numbers.end());
    r = tryFile(text, kColour);
    CHECK(r.exit_code == 1);
    CHECK(r.err.find("not an avatar stream file") != std::string::npos);

    r = play("--model " + kColour + " --stream-file " + dir.file("missing.aams") + " -o " + out, dir);
    CHECK(r.exit_code == 1);
    CHECK(r.err.find("missing.aams: cannot open") != std::string::npos);
    CHECK(readText(out) == "earlier output");

    r = play("--model " + kColour + " --stream-file " + stream + " --params-file x -o " + out, dir);
    CHECK(r.exit_code == 2);
}

namespace {

// The byte offset of each packet record (u16 length + packet) of a stream file, and where its
// end record starts.
std::vector<std::size_t> packetOffsets(const std::vector<std::uint8_t>& bytes, std::size_t* end_record)
{
    std::vector<std::size_t> offsets;
    std::size_t at = aamrt::stream::kFileHeaderBytes;
    while (at + 2 <= bytes.size() && (bytes[at] | bytes[at + 1] << 8) != 0) {
        offsets.push_back(at);
        at += 2 + (bytes[at] | bytes[at + 1] << 8);
    }
    *end_record = at;
    return offsets;
}

}  // namespace

TEST_CASE("aam-play --stream-file refuses a file with a lost or duplicated packet, or without its end record",
          "[stream]")
{
    Loaded f(kColour);
    const auto frames = sequence(f.model.modeCount(), 1);
    TempDir dir;
    const std::string stream = dir.file("talk.aams");
    writeStreamFile(f, stream, frames);  // a key frame every 10 packets
    const auto bytes = readBytes(stream);
    std::size_t end_record = 0;
    const auto at = packetOffsets(bytes, &end_record);
    REQUIRE(at.size() == frames.size());
    REQUIRE((bytes[at[10] + 2] & 0x08) != 0);  // packet 10 is a key packet
    const std::string out = dir.file("out.y4m"), path = dir.file("bad.aams");
    auto tryFile = [&](const std::vector<std::uint8_t>& content) {
        std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char*>(content.data()),
                                                    std::streamsize(content.size()));
        return play("--model " + kColour + " --stream-file " + path + " --size 64x48 -o " + out, dir);
    };
    auto without = [&](std::size_t begin, std::size_t end) {
        auto cut = bytes;
        cut.erase(cut.begin() + long(begin), cut.begin() + long(end));
        return cut;
    };

    // The packet just before a key packet dropped: the key frame heals the decoder, the file
    // must still say what is missing.
    Run r = tryFile(without(at[9], at[10]));
    CHECK(r.exit_code == 1);
    CHECK(r.err.find("bad.aams: offset " + std::to_string(at[9]) +
                     ": packet 9 has sequence number 10, expected 9: a packet is missing before it") != std::string::npos);

    // A key packet twice.
    auto twice = bytes;
    twice.insert(twice.begin() + long(at[11]), bytes.begin() + long(at[10]), bytes.begin() + long(at[11]));
    r = tryFile(twice);
    CHECK(r.exit_code == 1);
    CHECK(r.err.find("bad.aams: offset " + std::to_string(at[11]) +
                     ": packet 11 has sequence number 10, expected 11: a packet is duplicated or out of order") !=
          std::string::npos);

    // Cut at a packet boundary: no end record.
    r = tryFile(without(at[15], bytes.size()));
    CHECK(r.exit_code == 1);
    CHECK(r.err.find("bad.aams: ends at offset " + std::to_string(at[15]) +
                     " after packet 15 without its end record: the file was cut short") != std::string::npos);
    r = tryFile(without(end_record, bytes.size()));
    CHECK(r.exit_code == 1);
    CHECK(r.err.find("without its end record") != std::string::npos);

    // An end record whose counts disagree (a CRC-valid record of a longer file), or bytes after it.
    auto longer = without(at[15], end_record);
    r = tryFile(longer);
    CHECK(r.exit_code == 1);
    CHECK(r.err.find("the end record counts " + std::to_string(frames.size()) + " packets") != std::string::npos);
    auto trailing = bytes;
    trailing.push_back(0);
    r = tryFile(trailing);
    CHECK(r.exit_code == 1);
    CHECK(r.err.find("data after the end record") != std::string::npos);

    // The complete file plays.
    r = tryFile(bytes);
    INFO(r.err);
    CHECK(r.exit_code == 0);
    CHECK(r.err.find("warning") == std::string::npos);
}

TEST_CASE("aam-play --stream-file plays a version 1 file (no end record) with a warning", "[stream]")
{
    Loaded f(kColour);
    const auto frames = sequence(f.model.modeCount(), 1);
    TempDir dir;
    const std::string stream = dir.file("talk.aams");
    writeStreamFile(f, stream, frames, 1, 1);  // packets of version 1, as then
    auto bytes = readBytes(stream);
    REQUIRE(bytes[8] == 2);
    bytes.resize(bytes.size() - aamrt::stream::kEndRecordBytes);
    bytes[8] = 1;  // format version 1, as written before end records existed
    const std::uint32_t crc = aamrt::crc32(bytes.data(), 36);
    for (int i = 0; i < 4; ++i)
        bytes[std::size_t(36 + i)] = std::uint8_t(crc >> (8 * i));
    const std::string old = dir.file("old.aams");
    std::ofstream(old, std::ios::binary).write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
    Run r = play("--model " + kColour + " --stream-file " + old + " --size 64x48 --raw -o " + dir.file("old.raw"), dir);
    INFO(r.err);
    CHECK(r.exit_code == 0);
    CHECK(r.err.find("old.aams: warning: a format version 1 file, written before stream files had an end record") !=
          std::string::npos);
    CHECK(readBytes(dir.file("old.raw")).size() == frames.size() * 64 * 48 * 3);
}

TEST_CASE("aam-play --stream-file checks the header before reading on: 256 MiB of zeros are refused at once",
          "[stream]")
{
    TempDir dir;
    const std::string err = dir.file("err.txt");
    int pipe_fds[2];
    REQUIRE(::pipe(pipe_fds) == 0);
    std::vector<std::string> owned = {kPlay, "--model", kColour, "--stream-file", "-", "-o", dir.file("x.y4m"), "-q"};
    std::vector<char*> argv;
    for (auto& a : owned)
        argv.push_back(a.data());
    argv.push_back(nullptr);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_adddup2(&actions, pipe_fds[0], 0);
    posix_spawn_file_actions_addclose(&actions, pipe_fds[1]);
    posix_spawn_file_actions_addopen(&actions, 2, err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    pid_t child = 0;
    REQUIRE(posix_spawn(&child, kPlay.c_str(), &actions, nullptr, argv.data(), environ) == 0);
    posix_spawn_file_actions_destroy(&actions);
    ::close(pipe_fds[0]);
    // Zeros until the reader goes away (EPIPE) or 256 MiB have been written (the 1 GB
    // was read whole before "bad magic").
    std::signal(SIGPIPE, SIG_IGN);
    const std::vector<char> zeros(1 << 16, 0);
    std::size_t written = 0;
    while (written < (std::size_t(256) << 20)) {
        const ssize_t n = ::write(pipe_fds[1], zeros.data(), zeros.size());
        if (n <= 0)
            break;
        written += std::size_t(n);
    }
    ::close(pipe_fds[1]);
    int status = 0;
    REQUIRE(waitpid(child, &status, 0) == child);
    const std::string log = readText(err);
    INFO(log);
    CHECK(WIFEXITED(status));
    CHECK(WEXITSTATUS(status) == 1);
    CHECK(log.find("-: offset 0: not an avatar stream file (bad magic)") != std::string::npos);
    // What was taken before the refusal: the header, stdio's buffer and the pipe's (64 KiB).
    CHECK(written < (std::size_t(4) << 20));
}

TEST_CASE("avatar stream over UDP: the source decodes real packets and counts refused ones", "[stream]")
{
    Loaded f(kColour), grey(kGrey);
    const auto frames = sequence(f.model.modeCount(), 1);
    aamrt::host::AvatarStreamSource source;
    char error[256];
    REQUIRE(source.open(f.model, "127.0.0.1", 0, error, sizeof error) == 0);
    REQUIRE(source.port() > 0);
    std::FILE* log = std::tmpfile();
    REQUIRE(log);
    const std::string target = "127.0.0.1:" + std::to_string(source.port());

    // A sender for another model: refused, logged once with both fingerprints.
    {
        aamrt::host::AvatarStreamSink foreign;
        aamrt::StreamSettings s = settingsFor(grey);
        REQUIRE(foreign.openUdp(target.c_str(), s, grey.sd.data()));
        for (int i = 0; i < 3; ++i)
            REQUIRE(foreign.send(frames[std::size_t(i)].c.data(), int(frames[0].c.size()), frames[std::size_t(i)].pose));
        REQUIRE(foreign.close());
    }
    // Not a stream, and a corrupted packet of the right one.
    aam::player::test::UdpSender raw(source.port());
    REQUIRE(raw.send({'/', 'a', 'a', 'm', '/', 'c', 0, 0, ',', 0, 0, 0}));
    aamrt::StreamEncoder encoder;
    REQUIRE(encoder.open(settingsFor(f), f.sd.data()) == aamrt::Status::Ok);
    const std::uint8_t* p = nullptr;
    std::size_t n = 0;
    REQUIRE(encoder.addFrame(frames[0].c.data(), int(frames[0].c.size()), frames[0].pose, &p, &n) == aamrt::Status::Ok);
    std::vector<std::uint8_t> corrupted(p, p + n);
    corrupted[5] ^= 1;
    REQUIRE(raw.send(corrupted));
    // Then the real stream, a frame at a time as a player takes them.
    aamrt::host::AvatarStreamSink sink;
    REQUIRE(sink.openUdp(target.c_str(), settingsFor(f), f.sd.data()));
    std::vector<std::vector<float>> received;
    for (const auto& frame : frames) {
        REQUIRE(sink.send(frame.c.data(), int(frame.c.size()), frame.pose));
        const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
        const float* c = nullptr;
        aamrt::Pose pose;
        while (std::chrono::steady_clock::now() < deadline) {
            REQUIRE(source.poll(log) >= 0);
            if (source.takeFrame(&c, &pose))
                break;
            std::this_thread::sleep_for(std::chrono::milliseconds(1));
        }
        REQUIRE(c);
        received.emplace_back(c, c + f.model.modeCount());
    }
    REQUIRE(sink.close());
    REQUIRE(received.size() == frames.size());  // loopback UDP: nothing lost
    CHECK(source.framesDropped() == 0);
    for (std::size_t i = 0; i < frames.size(); ++i)
        for (std::size_t j = 0; j < frames[i].c.size(); ++j)
            REQUIRE(std::fabs(received[i][j] - frames[i].c[j]) <= 0.5f * source.decoder().step(int(j)) * 1.0001f);
    const aamrt::StreamDecoder& d = source.decoder();
    CHECK(d.refusals(aamrt::StreamRefusal::ForeignModel) == 1);  // the foreign key frame
    CHECK(d.refusals(aamrt::StreamRefusal::BadCrc) == 1);      // the corrupted packet
    CHECK(d.refusals(aamrt::StreamRefusal::NoKeyFrame) == 2);  // the foreign deltas: no key frame was taken yet
    CHECK(d.refusals(aamrt::StreamRefusal::NotAStream) == 1);
    CHECK(d.framesLost() == 0);
    std::fflush(log);
    std::rewind(log);
    std::string logged;
    for (int ch; (ch = std::fgetc(log)) != EOF;)
        logged += char(ch);
    std::fclose(log);
    char expected[96];
    std::snprintf(expected, sizeof expected, "stream is for model %08x", unsigned(aamrt::modelFingerprint(grey.model)));
    CHECK(logged.find(expected) != std::string::npos);
    CHECK(logged.find("not an avatar stream packet") != std::string::npos);
}

TEST_CASE("avatar stream over UDP: a sender the check refuses is ignored and counted, not decoded", "[stream]")
{
    Loaded f(kColour);
    const auto frames = sequence(f.model.modeCount(), 1);
    aamrt::host::AvatarStreamSource source;
    char error[256];
    REQUIRE(source.open(f.model, "127.0.0.1", 0, error, sizeof error) == 0);
    std::FILE* log = std::tmpfile();
    REQUIRE(log);
    // A check that hears nobody on loopback (what --stream-allow does with aam::player::SenderAllow).
    bool hear_loopback = false;
    source.setSenderCheck(
        [](const void* context, std::uint32_t address) {
            return *static_cast<const bool*>(context) || ntohl(address) >> 24 != 127;
        },
        &hear_loopback, "--stream-allow 10.0.0.0/8");
    aamrt::host::AvatarStreamSink sink;
    REQUIRE(sink.openUdp(("127.0.0.1:" + std::to_string(source.port())).c_str(), settingsFor(f), f.sd.data()));
    for (int i = 0; i < 5; ++i)
        REQUIRE(sink.send(frames[std::size_t(i)].c.data(), int(frames[0].c.size()), frames[std::size_t(i)].pose));
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
    while (source.sendersRefused() < 5 && std::chrono::steady_clock::now() < deadline) {
        REQUIRE(source.poll(log) >= 0);
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    CHECK(source.sendersRefused() == 5);
    CHECK(source.framesReceived() == 0);
    CHECK(source.decoder().packetsTaken() == 0);
    CHECK(source.decoder().refused() == 0);  // never reached the decoder
    CHECK_FALSE(source.hasFrame());
    // Allowed again: the next key frame plays.
    hear_loopback = true;
    sink.requestKeyFrame();
    REQUIRE(sink.send(frames[5].c.data(), int(frames[0].c.size()), frames[5].pose));
    const float* c = nullptr;
    while (!c && std::chrono::steady_clock::now() < deadline) {
        REQUIRE(source.poll(log) >= 0);
        if (!source.takeFrame(&c, nullptr))
            std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    REQUIRE(sink.close());
    CHECK(c);
    CHECK(source.framesReceived() == 1);
    std::fflush(log);
    std::rewind(log);
    std::string logged;
    for (int ch; (ch = std::fgetc(log)) != EOF;)
        logged += char(ch);
    std::fclose(log);
    INFO(logged);
    CHECK(logged.find("aam-play: avatar stream: packet from 127.0.0.1:") != std::string::npos);
    CHECK(logged.find("ignored: not an allowed sender (--stream-allow 10.0.0.0/8)") != std::string::npos);
    CHECK(logged.find("ignored") == logged.rfind("ignored"));  // logged once
}

TEST_CASE("avatar stream sink: bad targets and settings are refused with a message", "[stream]")
{
    Loaded f(kColour);
    aamrt::host::AvatarStreamSink sink;
    CHECK_FALSE(sink.openUdp("localhost", settingsFor(f), f.sd.data()));
    CHECK(std::string(sink.error()).find("localhost: not HOST:PORT") != std::string::npos);
    CHECK_FALSE(sink.openUdp("127.0.0.1:70000", settingsFor(f), f.sd.data()));
    CHECK_FALSE(sink.openUdp("no-such-host.invalid:9100", settingsFor(f), f.sd.data()));
    CHECK(std::string(sink.error()).find("cannot resolve") != std::string::npos);
    aamrt::StreamSettings s = settingsFor(f);
    s.q = 0;
    CHECK_FALSE(sink.openFile("x.aams", s, f.sd.data()));
    CHECK(std::string(sink.error()).find("x.aams: avatar stream:") != std::string::npos);
    TempDir dir;
    CHECK_FALSE(sink.openFile(dir.path().c_str(), settingsFor(f), f.sd.data()));  // a folder
    CHECK(std::string(sink.error()).find(dir.path().string()) != std::string::npos);
}

#ifdef AAM_TEST_RUNS_TOOLS
// aam-play --input stream:PORT (a free port) showing `shown_frames` frames of 160x120 raw RGB
// while the sequence is sent to it over loopback UDP at about 25 fps with these settings (and,
// with `osc_too`, an OSC packet every tenth frame), until it exits (within 120 s). No timing is
// asserted: the limit is generous.
struct LiveRun {
    bool exited = false;
    int status = 0;
    int port = 0;
    std::string log;
    std::vector<std::vector<std::uint8_t>> shown;
};

LiveRun playLive(const Loaded& f, const aamrt::StreamSettings& settings, const std::vector<aam::stream::ParamFrame>& frames,
                 int shown_frames, bool osc_too, TempDir& dir)
{
    LiveRun run;
    run.port = freeUdpPort();
    const std::string out = dir.file("live.rgb"), err = dir.file("live.err");
    const std::string port_arg = "stream:" + std::to_string(run.port);
    std::vector<std::string> args = {kPlay,    "--model", kColour,         "--input",      port_arg,
                                     "--fps",  "25",      "--frames",      std::to_string(shown_frames),
                                     "--size", "160x120", "--stream-pose", "map",          "--raw",
                                     "-o",     out,       "-v"};
    std::vector<char*> argv;
    for (auto& a : args)
        argv.push_back(a.data());
    argv.push_back(nullptr);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 2, err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    pid_t child = 0;
    REQUIRE(posix_spawn(&child, kPlay.c_str(), &actions, nullptr, argv.data(), environ) == 0);
    posix_spawn_file_actions_destroy(&actions);

    aamrt::host::AvatarStreamSink sink;
    REQUIRE(sink.openUdp(("127.0.0.1:" + std::to_string(run.port)).c_str(), settings, f.sd.data()));
    aam::player::test::UdpSender notAStream(run.port);
    const std::vector<std::uint8_t> osc = aam::player::test::OscBuilder().string("/aam/c").string(",f").float32(1).bytes();
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
    for (std::size_t i = 0; std::chrono::steady_clock::now() < deadline; ++i) {
        const auto& frame = frames[i % frames.size()];
        REQUIRE(sink.send(frame.c.data(), int(frame.c.size()), frame.pose));
        if (osc_too && i % 10 == 5)
            notAStream.send(osc);  // refused and counted by the player
        if (waitpid(child, &run.status, WNOHANG) == child) {
            run.exited = true;
            break;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(40));
    }
    if (!run.exited) {
        kill(child, SIGKILL);
        waitpid(child, &run.status, 0);
    }
    REQUIRE(sink.close());
    run.log = readText(err);
    run.shown = splitFrames(readBytes(out), 160 * 120 * 3);
    return run;
}

// The mean face where the player shows it before the first frame of a stream.
std::vector<std::uint8_t> meanFace(Loaded& f)
{
    std::vector<std::uint8_t> mean(160 * 120 * 3);
    const std::vector<float> zeros(std::size_t(f.model.modeCount()), 0.0f);
    REQUIRE(f.renderer.render(zeros.data(), f.model.modeCount(), aamrt::defaultPose(f.model, 160, 120),
                              {mean.data(), 160, 120, 480, aamrt::PixelFormat::Rgb888}, {0, 0, 0}) == aamrt::Status::Ok);
    return mean;
}

TEST_CASE("loopback call: real parameters over UDP to aam-play --input stream:PORT", "[stream]")
{
    Loaded f(kColour);
    const auto frames = sequence(f.model.modeCount(), 4);
    TempDir dir;
    // The frames the receiver can show: the mean face (before the first packet) and every
    // decoded frame of the stream (the same whichever loop of the sequence brought it).
    const std::string stream = dir.file("talk.aams");
    writeStreamFile(f, stream, frames);
    aamrt::host::StreamFileReader reader;
    REQUIRE(reader.open(stream.c_str(), f.model));
    const auto decoded = expectedFrames(f, reader, 160, 120);
    const std::vector<std::uint8_t> mean = meanFace(f);

    const LiveRun run = playLive(f, settingsFor(f), frames, 100, true, dir);
    const std::string& log = run.log;
    INFO(log);
    REQUIRE(run.exited);
    REQUIRE(WIFEXITED(run.status));
    REQUIRE(WEXITSTATUS(run.status) == 0);
    // Every address of the machine by default; loopback is among the senders heard.
    CHECK(log.find("avatar stream on 0.0.0.0:" + std::to_string(run.port)) != std::string::npos);
    CHECK(log.find("senders allowed: local") != std::string::npos);
    // Packets sent before the player listened are lost; it then waits for a key frame, which
    // is the only kind of refusal a clean loopback run may show.
    CHECK(log.find("aam-play: avatar stream: ") != std::string::npos);
    CHECK(log.find("CRC mismatch") == std::string::npos);
    CHECK(log.find("another model") == std::string::npos);
    // The OSC packets sent to the stream's port are counted as refused, and the player's own
    // summary (stdin and OSC faults, of which there were none here) does not claim otherwise.
    CHECK(log.find("packet refused (not an avatar stream packet)") != std::string::npos);
    const std::size_t summary = log.find(" packets refused");
    REQUIRE(summary != std::string::npos);
    CHECK(std::atoi(log.c_str() + log.rfind(", ", summary) + 2) >= 1);
    CHECK(log.find("bad input lines/packets skipped") == std::string::npos);
    CHECK(log.find(" frames shown, ") != std::string::npos);

    REQUIRE(run.shown.size() == 100);
    std::set<std::size_t> distinct;
    std::size_t from_stream = 0;
    for (const auto& frame : run.shown) {
        if (frame == mean)
            continue;
        std::size_t match = decoded.size();
        for (std::size_t k = 0; k < decoded.size() && match == decoded.size(); ++k)
            if (frame == decoded[k])
                match = k;
        REQUIRE(match < decoded.size());  // every frame is one the stream carried
        distinct.insert(match);
        ++from_stream;
    }
    CHECK(from_stream > 40);      // the frames arrived
    CHECK(distinct.size() > 15);  // and the face moved through the sequence
}

// A stream that says it sends the expression apart from the pose (aam-track --frontal-c), to a
// player whose model cannot put the turn back (no C_BY_ANGLES: the 2D model here): said once,
// and not drawn; the player keeps showing the mean face rather than the face straight on.
TEST_CASE("loopback call: a stream of the expression apart is not drawn by a model that cannot turn it", "[stream]")
{
    Loaded f(kColour);
    const auto frames = sequence(f.model.modeCount(), 1);
    TempDir dir;
    aamrt::StreamSettings apart = settingsFor(f);
    apart.expression_apart = true;
    const LiveRun run = playLive(f, apart, frames, 50, false, dir);
    INFO(run.log);
    REQUIRE(run.exited);
    REQUIRE(WIFEXITED(run.status));
    CHECK(WEXITSTATUS(run.status) == 0);
    const std::string said = "avatar stream not drawn: the stream sends the expression apart from the head's pose";
    const std::size_t first = run.log.find(said);
    REQUIRE(first != std::string::npos);
    CHECK(run.log.find(said, first + 1) == std::string::npos);  // once
    CHECK(run.log.find("no C_BY_ANGLES") != std::string::npos);
    // The stream was heard (its frames taken, counted), and none drawn.
    const std::size_t received = run.log.find(" frames received");
    REQUIRE(received != std::string::npos);
    CHECK(std::atoi(run.log.c_str() + run.log.rfind("avatar stream: ", received) + 15) > 10);
    REQUIRE(run.shown.size() == 50);
    const std::vector<std::uint8_t> mean = meanFace(f);
    for (const auto& frame : run.shown)
        REQUIRE(frame == mean);
}
#endif

TEST_CASE("avatar stream over UDP: after a silence the source waits for a key frame again", "[stream]")
{
    Loaded f(kColour);
    const auto frames = sequence(f.model.modeCount(), 1);
    aamrt::host::AvatarStreamSource source;
    char error[256];
    REQUIRE(source.open(f.model, "127.0.0.1", 0, error, sizeof error) == 0);
    source.setSilenceResync(0.2);
    aamrt::StreamEncoder encoder;
    aamrt::StreamSettings s = settingsFor(f);
    s.key_interval = 100;
    REQUIRE(encoder.open(s, f.sd.data()) == aamrt::Status::Ok);
    aam::player::test::UdpSender sender(source.port());
    auto sendFrame = [&](std::size_t i) {
        const std::uint8_t* p = nullptr;
        std::size_t n = 0;
        REQUIRE(encoder.addFrame(frames[i].c.data(), int(frames[i].c.size()), frames[i].pose, &p, &n) ==
                aamrt::Status::Ok);
        REQUIRE(sender.send(std::vector<std::uint8_t>(p, p + n)));
    };
    auto pollUntil = [&](std::uint64_t handled) {
        const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
        const aamrt::StreamDecoder& d = source.decoder();
        while (d.packetsTaken() + d.refused() < handled && std::chrono::steady_clock::now() < deadline) {
            REQUIRE(source.poll() >= 0);
            std::this_thread::sleep_for(std::chrono::milliseconds(1));
        }
        REQUIRE(d.packetsTaken() + d.refused() == handled);
    };
    sendFrame(0);  // key
    sendFrame(1);
    pollUntil(2);
    CHECK(source.framesReceived() == 2);
    std::this_thread::sleep_for(std::chrono::milliseconds(400));  // longer than the 0.2 s asked for
    sendFrame(2);  // a delta after the silence: the sender may have restarted
    pollUntil(3);
    CHECK(source.framesReceived() == 2);
    CHECK(source.decoder().refusals(aamrt::StreamRefusal::NoKeyFrame) == 1);
    encoder.requestKeyFrame();
    sendFrame(3);
    pollUntil(4);
    CHECK(source.framesReceived() == 3);
}
