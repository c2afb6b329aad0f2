// The frame loop allocates nothing: malloc and operator new are counted while the player runs
// 300 frames with a script, OSC input (good and bad packets) and a framebuffer output.
// Own executable (the replacements would count Catch2's allocations elsewhere); not run under
// ASan, which replaces malloc itself.
#include "osc_packets.h"
#include "player.h"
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
