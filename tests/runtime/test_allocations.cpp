// Zero heap allocations after load: operator new/delete (every form) and the malloc family are
// replaced by counting versions (tools/bench/alloc_counter.cpp); 1,000 renders of real and synthetic models must allocate nothing.
// (Its own executable: the replacements are global. Not run under ASan, which owns malloc.)
#include "aamrt/renderer.h"
#include "alloc_counter.h"
#include "synthetic_model.h"

#include <catch2/catch.hpp>

#include <cstdlib>
#include <new>
#include <string>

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
    const long before = aam::alloc::count();
    for (int i = 0; i < frames; ++i) {
        for (int j = 0; j < model.modeCount(); ++j)
            c[std::size_t(j)] = model.modeSd(j) * float(((i + j) % 13) - 6) * 0.5f;  // -3..+3 sd
        const Frame frame{pixels.data(), 128, 128, 128 * 4, formats[i % 5]};
        Pose pose = defaultPose(model, 128, 128);
        pose.rotation = 0.01f * float(i % 50);
        // Every other frame in another light (an avatar stream's), which allocates nothing either.
        Light light;
        light.gain[i % 3] = 0.8f + 0.01f * float(i % 40);
        light.offset[(i + 1) % 3] = float(i % 30) - 15.0f;
        // A model with HEAD_3D turns its head every third frame (culling and the far-to-near sort).
        const HeadPose head{0.02f * float(i % 40) - 0.4f, 0.01f * float(i % 30) - 0.15f, 0.005f * float(i % 20)};
        // and every sixth from a pose c was seen at (the avatar stream's angles).
        const bool turned = model.hasHead3d() && i % 3 != 0;
        const HeadPose seen{0.1f, 0.05f, 0.0f};
        const Light* lit = i % 2 ? &light : nullptr;
        const Status st = turned && i % 6 == 1
                              ? renderer.render(c.data(), model.modeCount(), pose, frame, {20, 30, 40}, lit, head, seen)
                              : renderer.render(c.data(), model.modeCount(), pose, frame, {20, 30, 40}, lit,
                                                turned ? &head : nullptr);
        if (st != Status::Ok)
            FAIL("render failed");
    }
    return aam::alloc::count() - before;
}

}  // namespace

TEST_CASE("the counting allocator sees allocations", "[runtime][allocations]")
{
    const long before = aam::alloc::count();
    auto* p = new std::string(100, 'x');
    delete p;
    void* q = std::malloc(10);
    std::free(q);
    CHECK(aam::alloc::count() - before >= 2);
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
        for (const char* name : {"cootes-grey.aamq", "cootes-colour.aamq", "cootes-colour-dense.aamq", "franck-head3d.aamq"}) {
            const auto file = aamtest::readFile((std::string(AAM_RUNTIME_FIXTURES) + "/" + name).c_str());
            INFO(name);
            REQUIRE_FALSE(file.empty());
            CHECK(renderManyAndCount(file, 1000) == 0);
        }
    }
}
