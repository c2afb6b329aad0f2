// Zero heap allocations after load: operator new/delete (every form) and the malloc family are
// replaced by counting versions; 1,000 renders of real and synthetic models must allocate nothing.
// (Its own executable: the replacements are global. Not run under ASan, which owns malloc.)
#include "aamrt/renderer.h"
#include "synthetic_model.h"

#include <catch2/catch.hpp>

#include <atomic>
#include <cstdlib>
#include <malloc.h>
#include <new>
#include <string>

extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);
void __libc_free(void*);
}

namespace {
std::atomic<long> g_allocations{0};
}

extern "C" {
void* malloc(std::size_t n)
{
    ++g_allocations;
    return __libc_malloc(n);
}
void* calloc(std::size_t a, std::size_t b)
{
    ++g_allocations;
    return __libc_calloc(a, b);
}
void* realloc(void* p, std::size_t n)
{
    ++g_allocations;
    return __libc_realloc(p, n);
}
void* memalign(std::size_t a, std::size_t n)
{
    ++g_allocations;
    return __libc_memalign(a, n);
}
void* aligned_alloc(std::size_t a, std::size_t n)
{
    ++g_allocations;
    return __libc_memalign(a, n);
}
int posix_memalign(void** out, std::size_t a, std::size_t n)
{
    ++g_allocations;
    *out = __libc_memalign(a, n);
    return *out ? 0 : 12;
}
void free(void* p) { __libc_free(p); }
}

void* operator new(std::size_t n) { return std::malloc(n ? n : 1); }
void* operator new[](std::size_t n) { return std::malloc(n ? n : 1); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept { return std::malloc(n ? n : 1); }
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept { return std::malloc(n ? n : 1); }
void* operator new(std::size_t n, std::align_val_t a) { return aligned_alloc(std::size_t(a), (n + std::size_t(a) - 1) / std::size_t(a) * std::size_t(a)); }
void* operator new[](std::size_t n, std::align_val_t a) { return operator new(n, a); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }

using namespace aamrt;

namespace {

long renderManyAndCount(const std::vector<std::uint8_t>& file, int frames)
{
    aamtest::AlignedBytes bytes(file);
    Model model;
    Diagnostic d;
    REQUIRE(model.load(bytes.data.get(), bytes.size, &d) == Status::Ok);
    aamtest::AlignedBytes arena(std::vector<std::uint8_t>(arenaBytes(model)));
    Renderer renderer;
    REQUIRE(renderer.init(model, arena.data.get(), arena.size) == Status::Ok);
    // 128x128 keeps the 1,000 frames quick under qemu in the cross-build stage.
    std::vector<std::uint8_t> pixels(128 * 128 * 4);
    std::vector<float> c(std::size_t(model.modeCount()));
    const PixelFormat formats[] = {PixelFormat::Gray8, PixelFormat::Rgb888, PixelFormat::Rgb565, PixelFormat::Rgb565Be,
                                   PixelFormat::Xrgb8888};
    const long before = g_allocations.load();
    for (int i = 0; i < frames; ++i) {
        for (int j = 0; j < model.modeCount(); ++j)
            c[std::size_t(j)] = model.modeSd(j) * float(((i + j) % 13) - 6) * 0.5f;  // -3..+3 sd
        const Frame frame{pixels.data(), 128, 128, 128 * 4, formats[i % 5]};
        Pose pose = defaultPose(model, 128, 128);
        pose.rotation = 0.01f * float(i % 50);
        if (renderer.render(c.data(), model.modeCount(), pose, frame, {20, 30, 40}) != Status::Ok)
            FAIL("render failed");
    }
    return g_allocations.load() - before;
}

}  // namespace

TEST_CASE("the counting allocator sees allocations", "[runtime][allocations]")
{
    const long before = g_allocations.load();
    auto* p = new std::string(100, 'x');
    delete p;
    void* q = std::malloc(10);
    std::free(q);
    CHECK(g_allocations.load() - before >= 2);
}

TEST_CASE("1,000 renders after load allocate nothing", "[runtime][allocations]")
{
    SECTION("synthetic colour model, subdivided")
    {
        CHECK(renderManyAndCount(aam::aamq::write(aamtest::syntheticContent(3, true, 40)), 1000) == 0);
    }
    SECTION("synthetic grey model, dense")
    {
        CHECK(renderManyAndCount(aam::aamq::write(aamtest::syntheticContent(1, false, 40)), 1000) == 0);
    }
    SECTION("the committed Cootes fixtures")
    {
        for (const char* name : {"cootes-grey.aamq", "cootes-colour.aamq"}) {
            const auto file = aamtest::readFile((std::string(AAM_RUNTIME_FIXTURES) + "/" + name).c_str());
            INFO(name);
            REQUIRE_FALSE(file.empty());
            CHECK(renderManyAndCount(file, 1000) == 0);
        }
    }
}
