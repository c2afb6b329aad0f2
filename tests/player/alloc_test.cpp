// The frame loop allocates nothing: malloc and operator new are counted while the player runs
// 300 frames with a script, OSC input (good and bad packets) and a framebuffer output, and while
// the avatar stream input (aam-play --input stream:PORT) receives, refuses and decodes packets
// and the runtime renders its frames.
// Own executable (the replacements would count Catch2's allocations elsewhere); not run under
// ASan, which replaces malloc itself.
#include "aamrt/avatar_stream.h"
#include "aamrt/renderer.h"
#include "avatar_stream_io.h"
#include "osc_packets.h"
#include "param_sequence.h"
#include "player.h"
#include "synthetic_model.h"
#include "test_helpers.h"
#include "test_pattern.h"

#include <catch2/catch.hpp>

#include <atomic>
#include <cstdlib>
#include <new>

extern "C" {
void* __libc_malloc(size_t);
void* __libc_calloc(size_t, size_t);
void* __libc_realloc(void*, size_t);
void* __libc_memalign(size_t, size_t);
void __libc_free(void*);
}

namespace {
std::atomic<bool> gCounting{false};
std::atomic<long> gAllocations{0};
void count()
{
    if (gCounting.load(std::memory_order_relaxed))
        gAllocations.fetch_add(1, std::memory_order_relaxed);
}
}  // namespace

extern "C" {
void* malloc(size_t n) { count(); return __libc_malloc(n); }
void* calloc(size_t n, size_t size) { count(); return __libc_calloc(n, size); }
void* realloc(void* p, size_t n) { count(); return __libc_realloc(p, n); }
void* memalign(size_t a, size_t n) { count(); return __libc_memalign(a, n); }
void* aligned_alloc(size_t a, size_t n) { count(); return __libc_memalign(a, n); }
int posix_memalign(void** p, size_t a, size_t n)
{
    count();
    *p = __libc_memalign(a, n);
    return *p ? 0 : ENOMEM;
}
void free(void* p) { __libc_free(p); }
}

void* operator new(size_t n)
{
    count();
    if (void* p = __libc_malloc(n ? n : 1))
        return p;
    throw std::bad_alloc();
}
void* operator new[](size_t n) { return operator new(n); }
void operator delete(void* p) noexcept { __libc_free(p); }
void operator delete[](void* p) noexcept { __libc_free(p); }
void operator delete(void* p, size_t) noexcept { __libc_free(p); }
void operator delete[](void* p, size_t) noexcept { __libc_free(p); }

using namespace aam::player;
using aam::player::test::OscBuilder;

TEST_CASE("player frame loop: no allocation per frame")
{
    aam::player::test::TempDir dir;
    ExpressionTable space({3.0f, 3.0f, 3.0f});
    space.add("smile", {1.0f, 1.0f, 1.0f});
    std::string script = dir.file("s.script");
    aam::player::test::writeText(script, "loop\n0 neutral\n1 smile\n2 0.5 -0.5 0.1 linear\n3 neutral\n");
    PlayerOptions o;
    o.display = DisplayKind::Fbdev;
    o.displayPath = dir.file("fb");
    o.haveFbMode = true;
    o.fbMode = xrgb8888Layout(48, 32);
    o.rotate = 90;
    o.script = script;
    o.oscInput = true;
    o.oscPort = 0;
    o.pace = false;
    o.verbose = 1;
    // Unbuffered like stderr: a buffered stream would allocate its buffer at the first log line.
    std::FILE* log = std::tmpfile();
    REQUIRE(log);
    std::setvbuf(log, nullptr, _IONBF, 0);
    Player player;
    Diagnostic diag;
    REQUIRE(player.open(o, space, diag, log) == 0);
    Display& d = *player.display();
    std::vector<uint8_t> pixels(size_t(d.frameWidth()) * d.frameHeight() * 3);
    Frame frame{pixels.data(), d.frameWidth(), d.frameHeight(), d.frameWidth() * 3, PixelFormat::Rgb888};
    aam::player::test::UdpSender sender(player.oscPort());
    auto good = OscBuilder().string("/aam/expr").string(",sf").string("smile").float32(0.5f).bytes();
    auto bad = OscBuilder().string("/aam/c").string(",s").string("x").bytes();
    auto unknown = OscBuilder().string("/aam/expr").string(",s").string("frown").bytes();

    const float* c = nullptr;
    gAllocations = 0;
    gCounting = true;
    for (int i = 0; i < 300; ++i) {
        if (i % 10 == 5) {
            sender.send(good);
            sender.send(bad);
            sender.send(unknown);
        }
        if (player.beginFrame(&c, diag) != 1)
            break;
        renderTestPattern(space, c, frame);
        if (player.endFrame(frame, diag) != 0)
            break;
    }
    gCounting = false;
    CHECK(player.framesShown() == 300);
    CHECK(player.faults().total() > 0);  // the bad packets were handled in the loop
    CHECK(gAllocations.load() == 0);
    REQUIRE(player.finish(diag) == 0);
    std::fclose(log);
}

TEST_CASE("avatar stream input: no allocation per frame")
{
    const auto bytes = aamtest::readFile(AAM_RUNTIME_FIXTURES "/cootes-colour-dense.aamq");
    aamtest::AlignedBytes model_bytes(bytes);
    aamrt::Model model;
    REQUIRE(model.load(model_bytes.data.get(), model_bytes.size) == aamrt::Status::Ok);
    aamtest::AlignedBytes arena(std::vector<std::uint8_t>(aamrt::arenaBytes(model)));
    aamrt::Renderer renderer;
    REQUIRE(renderer.init(model, arena.data.get(), arena.size) == aamrt::Status::Ok);
    std::vector<float> sd;
    for (int i = 0; i < model.modeCount(); ++i)
        sd.push_back(model.modeSd(i));

    // Real packets made before counting: the photo sequence, interpolated, in 2-frame packets,
    // and a corrupted and a foreign-looking one.
    std::vector<aam::stream::ParamFrame> keys;
    std::string error;
    REQUIRE(aam::stream::readParamSequence(AAM_STREAM_SEQUENCE, model.modeCount(), keys, error));
    const auto frames = aam::stream::interpolateSequence(keys, 4);
    aamrt::StreamSettings s;
    s.model_id = aamrt::modelFingerprint(model);
    s.mode_count = model.modeCount();
    s.frame_width = 640;
    s.frame_height = 480;
    s.frames_per_packet = 2;
    s.key_interval = 10;
    aamrt::StreamEncoder encoder;
    REQUIRE(encoder.open(s, sd.data()) == aamrt::Status::Ok);
    std::vector<std::vector<uint8_t>> packets;
    for (const auto& f : frames) {
        const uint8_t* p = nullptr;
        size_t n = 0;
        REQUIRE(encoder.addFrame(f.c.data(), int(f.c.size()), f.pose, &p, &n) == aamrt::Status::Ok);
        if (n)
            packets.emplace_back(p, p + n);
    }
    std::vector<uint8_t> corrupted = packets[3];
    corrupted[2] ^= 0x40;
    const std::vector<uint8_t> not_stream = {'/', 'a', 'a', 'm', '/', 'c', 0, 0, ',', 0, 0, 0};

    aamrt::host::AvatarStreamSource source;
    char message[256];
    REQUIRE(source.open(model, "127.0.0.1", 0, message, sizeof message) == 0);
    aam::player::test::UdpSender sender(source.port());
    std::FILE* log = std::tmpfile();
    REQUIRE(log);
    std::setvbuf(log, nullptr, _IONBF, 0);
    std::vector<uint8_t> pixels(240 * 240 * 2);
    const aamrt::Frame frame{pixels.data(), 240, 240, 480, aamrt::PixelFormat::Rgb565};
    const float* c = nullptr;
    aamrt::Pose pose;
    gAllocations = 0;
    gCounting = true;
    int rendered = 0;
    for (int i = 0; i < 300; ++i) {
        sender.send(packets[size_t(i) % packets.size()]);
        if (i % 25 == 7) {
            sender.send(corrupted);
            sender.send(not_stream);
        }
        if (source.poll(log) < 0)
            break;
        if (source.takeFrame(&c, &pose) || source.hasFrame()) {
            const aamrt::Pose placed = aamrt::host::mapPoseToDisplay(source.heldPose(), 640, 480, 240, 240);
            if (renderer.render(source.heldParams(), model.modeCount(), placed, frame, {0, 0, 0}) == aamrt::Status::Ok)
                ++rendered;
        }
    }
    gCounting = false;
    CHECK(rendered > 250);
    CHECK(source.framesReceived() > 250);
    CHECK(source.decoder().refusals(aamrt::StreamRefusal::BadCrc) > 0);  // the bad packets were handled in the loop
    CHECK(source.decoder().refusals(aamrt::StreamRefusal::NotAStream) > 0);
    CHECK(gAllocations.load() == 0);
    std::fclose(log);
}
