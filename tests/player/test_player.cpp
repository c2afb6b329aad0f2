// The frame loop end to end without a model: script or OSC input drive c, the test-pattern
// renderer draws it into a caller-owned frame, the player shows it on a file-backed
// framebuffer, and the file's pixels are checked.
#include "osc_packets.h"
#include "player.h"
#include "stop_signal.h"
#include "test_helpers.h"
#include "test_pattern.h"

#include <catch2/catch.hpp>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <pthread.h>
#include <cmath>
#include <thread>
#include <vector>

using namespace aam::player;
using aam::player::test::OscBuilder;
using aam::player::test::TempDir;
using aam::player::test::UdpSender;

namespace {

constexpr int kSize = 32;

PlayerOptions fakeDisplayOptions(const TempDir& dir)
{
    PlayerOptions o;
    o.display = DisplayKind::Fbdev;
    o.displayPath = dir.file("fb");
    o.haveFbMode = true;
    o.fbMode = rgb565Layout(kSize, kSize);
    o.pace = false;
    return o;
}

// White pixels in the fake framebuffer row y (RGB565 words).
int whiteInRow(const std::string& fbPath, int y)
{
    std::vector<uint8_t> fb = aam::player::test::readBytes(fbPath);
    int white = 0;
    for (int x = 0; x < kSize; ++x) {
        size_t at = size_t(y * kSize + x) * 2;
        white += (fb[at] | fb[at + 1] << 8) == 0xFFFF;
    }
    return white;
}

// The test pattern's bar row of parameter i for a 32x32 frame and `bars` parameters.
int barRow(int i, int bars) { return kSize / 2 + i * ((kSize / 2) / bars) + 1; }

struct FrameBuffer {
    std::vector<uint8_t> pixels;
    Frame frame;
    explicit FrameBuffer(Display& d)
    {
        frame.width = d.frameWidth();
        frame.height = d.frameHeight();
        frame.format = d.preferredFormat();
        frame.stride = frame.width * bytesPerPixel(frame.format);
        pixels.resize(size_t(frame.stride) * frame.height);
        frame.pixels = pixels.data();
    }
};

}  // namespace

TEST_CASE("player: a script drives c frame by frame at the frame's time, shown on the framebuffer")
{
    TempDir dir;
    ExpressionTable space({3.0f, 3.0f});
    space.add("smile", {1.5f, -3.0f});
    std::string script = dir.file("wave.script");
    aam::player::test::writeText(script, "0 neutral\n1 smile 2\n");  // smile 2 -> (3, -6) clamped to (3, -3)
    PlayerOptions o = fakeDisplayOptions(dir);
    o.script = script;
    o.interpolation = Interpolation::Linear;
    o.fps = 10;
    o.frames = 11;
    o.onStop = StopAction::Keep;
    Player player;
    Diagnostic diag;
    REQUIRE(player.open(o, space, diag) == 0);
    REQUIRE(player.display());
    CHECK(player.display()->frameWidth() == kSize);
    FrameBuffer buffer(*player.display());
    CHECK(buffer.frame.format == PixelFormat::Rgb565);

    const float* c = nullptr;
    int frames = 0;
    while (player.beginFrame(&c, diag) == 1) {
        CHECK(player.frameIndex() == frames);
        double t = frames / 10.0;
        CHECK(c[0] == Approx(3.0 * t).margin(1e-5));
        CHECK(c[1] == Approx(std::max(-6.0 * t, -3.0)).margin(1e-5));  // clamped to the limit
        renderTestPattern(space, c, buffer.frame);
        REQUIRE(player.endFrame(buffer.frame, diag) == 0);
        ++frames;
    }
    CHECK(frames == 11);
    CHECK(player.framesShown() == 11);
    REQUIRE(player.finish(diag) == 0);
    // The last frame (c0 = 3: full bar right of the centre, 16 + 1 pixels; c1 = -3 the left).
    CHECK(whiteInRow(o.displayPath, barRow(0, 2)) == 16);
    CHECK(whiteInRow(o.displayPath, barRow(1, 2)) == 16);
}

TEST_CASE("player: OSC packets over loopback change the rendered frames")
{
    TempDir dir;
    ExpressionTable space({3.0f, 3.0f});
    PlayerOptions o = fakeDisplayOptions(dir);
    o.oscInput = true;
    o.oscPort = 0;
    o.smoothing = 0.0;
    o.onStop = StopAction::Blank;
    o.background = {0, 0, 255};
    Player player;
    Diagnostic diag;
    REQUIRE(player.open(o, space, diag) == 0);
    FrameBuffer buffer(*player.display());
    const float* c = nullptr;

    REQUIRE(player.beginFrame(&c, diag) == 1);
    CHECK(c[0] == 0.0f);  // no input yet: the mean face
    renderTestPattern(space, c, buffer.frame);
    REQUIRE(player.endFrame(buffer.frame, diag) == 0);
    CHECK(whiteInRow(o.displayPath, barRow(0, 2)) == 1);  // just the centre

    UdpSender sender(player.oscPort());
    REQUIRE(sender.send(OscBuilder().string("/aam/c").string(",ff").float32(1.5f).float32(-3.0f).bytes()));
    bool arrived = false;
    for (int i = 0; i < 2000 && !arrived; ++i) {
        REQUIRE(player.beginFrame(&c, diag) == 1);
        arrived = c[0] == 1.5f;
        renderTestPattern(space, c, buffer.frame);
        REQUIRE(player.endFrame(buffer.frame, diag) == 0);
        if (!arrived)
            std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    REQUIRE(arrived);
    CHECK(c[1] == -3.0f);
    CHECK(whiteInRow(o.displayPath, barRow(0, 2)) == 9);   // centre 16 to 16 + round(0.5 * 15) = 24
    CHECK(whiteInRow(o.displayPath, barRow(1, 2)) == 16);  // 1 .. 16

    // Stopping blanks the display to the background colour.
    requestStop();
    CHECK(player.beginFrame(&c, diag) == 0);
    clearStopRequest();
    REQUIRE(player.finish(diag) == 0);
    std::vector<uint8_t> fb = aam::player::test::readBytes(o.displayPath);
    for (size_t i = 0; i < fb.size(); i += 2)
        REQUIRE((fb[i] | fb[i + 1] << 8) == 0x001F);
}

TEST_CASE("player: live targets are eased in with the smoothing time constant")
{
    TempDir dir;
    ExpressionTable space({3.0f});
    PlayerOptions o = fakeDisplayOptions(dir);
    o.oscInput = true;
    o.oscPort = 0;
    o.fps = 30;
    o.smoothing = 0.1;
    Player player;
    Diagnostic diag;
    REQUIRE(player.open(o, space, diag) == 0);
    FrameBuffer buffer(*player.display());
    UdpSender sender(player.oscPort());
    REQUIRE(sender.send(OscBuilder().string("/aam/c").string(",f").float32(2.0f).bytes()));
    const float* c = nullptr;
    for (int i = 0; i < 2000 && player.liveTarget().updates() == 0; ++i) {
        REQUIRE(player.beginFrame(&c, diag) == 1);
        REQUIRE(player.endFrame(buffer.frame, diag) == 0);
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    REQUIRE(player.liveTarget().updates() == 1);
    const double alpha = 1 - std::exp(-1.0 / 30 / 0.1);
    // The frame that took the target made the first step; each further frame one more.
    double expected = 2.0 * alpha;
    CHECK(c[0] == Approx(expected));
    for (int k = 0; k < 5; ++k) {
        REQUIRE(player.beginFrame(&c, diag) == 1);
        expected += (2.0 - expected) * alpha;
        CHECK(c[0] == Approx(expected));
    }
}

TEST_CASE("player: a missing script or a taken port fails at open with the reason")
{
    TempDir dir;
    ExpressionTable space({3.0f});
    PlayerOptions o;
    o.script = dir.file("none.script");
    Player player;
    Diagnostic diag;
    CHECK(player.open(o, space, diag) == -ENOENT);
    CHECK(std::string(diag.text).find("none.script: cannot open script: No such file") != std::string::npos);

    PlayerOptions d;
    d.display = DisplayKind::Drm;
    d.displayPath = dir.file("card9");
    Player drm;
    CHECK(drm.open(d, space, diag) < 0);
    CHECK(std::string(diag.text).find("card9") != std::string::npos);
}

TEST_CASE("player: SIGTERM wakes the frame clock's sleep and stops the loop")
{
    ExpressionTable space({3.0f});
    PlayerOptions o;
    o.fps = 0.2;  // a 5 s slot: only the signal can end the wait early
    Player player;
    Diagnostic diag;
    REQUIRE(player.open(o, space, diag) == 0);
    const float* c = nullptr;
    REQUIRE(player.beginFrame(&c, diag) == 1);  // frame 0 is due at once
    Frame none;
    REQUIRE(player.endFrame(none, diag) == 0);
    pthread_t main = pthread_self();
    std::thread sender([main] {
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
        pthread_kill(main, SIGTERM);  // to this thread, which sleeps in clock_nanosleep
    });
    const int64_t start = monotonicNanoseconds();
    CHECK(player.beginFrame(&c, diag) == 0);
    const double waited = double(monotonicNanoseconds() - start) / 1e9;
    sender.join();
    CHECK(waited < 4.0);  // well before frame 1's slot at 5 s
    CHECK(stopRequested());
    clearStopRequest();
    CHECK(player.framesShown() == 1);
}

TEST_CASE("player: --frames and --timeout stop, and so does the end of stdin")
{
    ExpressionTable space({3.0f});
    Diagnostic diag;
    Frame none;
    const float* c = nullptr;
    {
        PlayerOptions o;
        o.frames = 3;
        o.pace = false;
        Player player;
        REQUIRE(player.open(o, space, diag) == 0);
        int frames = 0;
        while (player.beginFrame(&c, diag) == 1 && frames < 100) {
            REQUIRE(player.endFrame(none, diag) == 0);
            ++frames;
        }
        CHECK(frames == 3);
    }
    {
        PlayerOptions o;
        o.fps = 100;
        o.timeout = 0.2;  // 20 slots, paced by the clock
        Player player;
        REQUIRE(player.open(o, space, diag) == 0);
        int frames = 0;
        while (player.beginFrame(&c, diag) == 1 && frames < 10000) {
            REQUIRE(player.endFrame(none, diag) == 0);
            ++frames;
        }
        CHECK(frames + int(player.dropped()) == 20);
        CHECK(player.frameIndex() == 20);
    }
}

TEST_CASE("placeFace: the face fills the display less the margin, centred")
{
    Placement p = placeFace(100, 50, 240, 240, 0.05);  // 12 px border: 216 wide
    CHECK(p.scale == Approx(2.16));
    CHECK(p.offsetX == Approx(12.0));
    CHECK(p.offsetY == Approx((240 - 108) / 2.0));
    Placement tall = placeFace(50, 100, 320, 240, 0.0);
    CHECK(tall.scale == Approx(2.4));
    CHECK(tall.offsetX == Approx((320 - 120) / 2.0));
    CHECK(tall.offsetY == Approx(0.0).margin(1e-9));  // aarch64 may contract to -1e-14
}

TEST_CASE("player: 2 s at 30 fps is 60 frames, and keyframe frames carry the keyframes' c exactly")
{
    aam::player::test::TempDir dir;
    ExpressionTable space({3.0f, 3.0f});
    space.add("smile", {1.0f, -0.5f});
    std::string script = dir.file("two.script");
    aam::player::test::writeText(script, "0 neutral\n0.5 0.25 0.5\n1.5 smile 0.8\n2 neutral\n");
    PlayerOptions o;
    o.script = script;
    o.fps = 30;
    o.timeout = 2.0;
    o.pace = false;  // as for file outputs: no sleeping, same frames
    Player player;
    Diagnostic diag;
    REQUIRE(player.open(o, space, diag) == 0);
    Frame none;
    const float* c = nullptr;
    std::vector<std::vector<float>> frames;
    while (player.beginFrame(&c, diag) == 1) {
        frames.push_back({c[0], c[1]});
        REQUIRE(player.endFrame(none, diag) == 0);
    }
    REQUIRE(frames.size() == 60);
    CHECK(frames[0] == std::vector<float>{0.0f, 0.0f});
    CHECK(frames[15] == std::vector<float>{0.25f, 0.5f});  // t = 0.5
    CHECK(frames[45] == std::vector<float>{0.8f, -0.4f});  // t = 1.5: smile 0.8
    CHECK(frames[30][0] == Approx(0.25 + (0.8 - 0.25) * 0.5));  // t = 1.0, half way, smooth(0.5) = 0.5
}

TEST_CASE("player: a script played only into files ends at its last keyframe, and --loop repeats it")
{
    TempDir dir;
    ExpressionTable space({3.0f, 3.0f});
    std::string script = dir.file("idle.script");
    aam::player::test::writeText(script, "loop\n0 neutral linear\n1.5 1 -1\n");
    PlayerOptions o;  // no display, no live input: aam-play -o FILE
    o.script = script;
    o.fps = 10;
    o.pace = false;
    // Frames until the player stops, with a cap so that a player that never stops fails here.
    auto run = [&space](const PlayerOptions& options, std::vector<std::vector<float>>& seen) {
        Player player;
        Diagnostic diag;
        REQUIRE(player.open(options, space, diag) == 0);
        const float* c = nullptr;
        while (seen.size() < 1000 && player.beginFrame(&c, diag) == 1) {
            seen.push_back({c[0], c[1]});
            Frame none{};
            REQUIRE(player.endFrame(none, diag) == 0);
        }
        REQUIRE(player.finish(diag) == 0);
    };

    std::vector<std::vector<float>> once;
    run(o, once);
    REQUIRE(once.size() == 16);  // t = 0, 0.1, ..., 1.5: the last frame is the last keyframe
    CHECK(once.back()[0] == Approx(1.0f));
    CHECK(once.back()[1] == Approx(-1.0f));

    o.loop = true;
    o.frames = 40;
    std::vector<std::vector<float>> looped;
    run(o, looped);
    REQUIRE(looped.size() == 40);
    CHECK(looped[20][0] == Approx(looped[5][0]).margin(1e-5));  // t = 2.0 plays t = 0.5 again
    CHECK(looped[20][0] == Approx(1.0f / 3).margin(1e-5));

    // An explicit length decides: --frames with the script's own loop line keeps looping.
    o.loop = false;
    o.frames = 25;
    std::vector<std::vector<float>> limited;
    run(o, limited);
    REQUIRE(limited.size() == 25);
    CHECK(limited[20][0] == Approx(1.0f / 3).margin(1e-5));
}
