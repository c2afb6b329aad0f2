// The committed real models (exported from the bundled Cootes photos by `aam export`, grey and
// colour): they load, render the mean face in the frame's middle, and every mode and expression
// renders. Runs in the cross builds too, so it is the board-side proof on real data.
#include "aamrt/renderer.h"
#include "synthetic_model.h"

#include <catch2/catch.hpp>

#include <string>

using namespace aamrt;

namespace {

const char* const kFixtures[] = {"cootes-grey.aamq", "cootes-colour.aamq", "cootes-colour-dense.aamq"};

// A committed fixture in an aligned buffer (which the loaded model points into).
aamtest::AlignedBytes fixtureBytes(const char* name)
{
    const auto file = aamtest::readFile((std::string(AAM_RUNTIME_FIXTURES) + "/" + name).c_str());
    REQUIRE_FALSE(file.empty());
    return aamtest::AlignedBytes(file);
}

}  // namespace

TEST_CASE("the committed Cootes fixtures load and render a face", "[runtime][fixture]")
{
    for (const char* name : kFixtures) {
        INFO(name);
        const aamtest::AlignedBytes bytes = fixtureBytes(name);
        Model model;
        Diagnostic d;
        REQUIRE(model.load(bytes.data.get(), bytes.size, &d) == Status::Ok);
        CHECK(model.pointCount() == 58);
        CHECK(model.channels() == (std::string(name).find("colour") != std::string::npos ? 3 : 1));
        aamtest::AlignedBytes arena(std::vector<std::uint8_t>(arenaBytes(model)));
        Renderer renderer;
        REQUIRE(renderer.init(model, arena.data.get(), arena.size) == Status::Ok);
        std::vector<std::uint8_t> pixels(240 * 240 * 3);
        const Frame frame{pixels.data(), 240, 240, 240 * 3, PixelFormat::Rgb888};
        REQUIRE(renderer.render(nullptr, 0, defaultPose(model, 240, 240), frame, {0, 0, 255}) == Status::Ok);
        // A face fills a good part of the frame; the corners stay background.
        CHECK(renderer.lastCoveredPixels() > 240 * 240 / 3);
        CHECK((pixels[0] == 0 && pixels[1] == 0 && pixels[2] == 255));
        const std::uint8_t* centre = pixels.data() + (120 * 240 + 120) * 3;
        CHECK(!(centre[0] == 0 && centre[1] == 0 && centre[2] == 255));
        // Every mode at +-3 sd changes the picture and keeps it a face of similar size.
        std::vector<float> c(std::size_t(model.modeCount()), 0.0f);
        const std::vector<std::uint8_t> mean = pixels;
        for (int j = 0; j < model.modeCount(); ++j)
            for (float sd : {-3.0f, 3.0f}) {
                c.assign(c.size(), 0.0f);
                c[std::size_t(j)] = sd * model.modeSd(j);
                REQUIRE(renderer.render(c.data(), int(c.size()), defaultPose(model, 240, 240), frame, {0, 0, 255}) ==
                        Status::Ok);
                INFO("mode " << j << " at " << sd << " sd");
                CHECK(pixels != mean);
                CHECK(renderer.lastCoveredPixels() > 240 * 240 / 4);
            }
        for (int e = 0; e < model.expressionCount(); ++e) {
            REQUIRE(model.expressionParams(e, c.data()));
            CHECK(renderer.render(c.data(), int(c.size()), defaultPose(model, 240, 240), frame, {}) == Status::Ok);
        }
    }
}

// The SIMD kernels (AVX-512, AVX2, SSE2, NEON) compute the portable code's integers exactly:
// the fixtures (grey dense, colour subdivided and dense), every format, pose and the mode sweep
// give the same bytes with the widest kernels, without AVX-512, without AVX2, and with no SIMD.
TEST_CASE("the SIMD kernels render exactly the portable frames of the Cootes fixtures", "[runtime][fixture]")
{
    for (const char* name : kFixtures) {
        INFO(name);
        const aamtest::AlignedBytes bytes = fixtureBytes(name);
        Model model;
        REQUIRE(model.load(bytes.data.get(), bytes.size, nullptr) == Status::Ok);
        int frames = 0;
        CHECK(aamtest::simdPathMismatches(model, Renderer::Simd::Widest, Renderer::Simd::None, &frames) == 0);
        CHECK(frames > 300);
        CHECK(aamtest::simdPathMismatches(model, Renderer::Simd::Widest, Renderer::Simd::NoAvx512, &frames) == 0);
        CHECK(aamtest::simdPathMismatches(model, Renderer::Simd::NoAvx512, Renderer::Simd::NoAvx2, &frames) == 0);
    }
    Renderer probe;
    if (!probe.usesAvx512())
        WARN("this CPU has no AVX-512 (or it is not an x86-64 build): Widest and NoAvx512 took the same path");
    if (!probe.usesAvx2())
        WARN("this CPU has no AVX2 (or it is not an x86-64 build): Widest and NoAvx2 took the same path");
}
