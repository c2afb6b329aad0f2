// The renderer on hand-built models whose every pixel can be predicted: exact texture at the
// identity pose, modes, clamping, NaN handling, rotation, every pixel format, and bad arguments.
#include "aamrt/renderer.h"
#include "synthetic_model.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <vector>

using namespace aamrt;

namespace {

struct Loaded {
    explicit Loaded(const aam::aamq::Content& content) : bytes(aam::aamq::write(content))
    {
        REQUIRE(model.load(bytes.data.get(), bytes.size) == Status::Ok);
        arena.resize(arenaBytes(model) + 16);
        void* aligned = reinterpret_cast<void*>((reinterpret_cast<std::uintptr_t>(arena.data()) + 15) / 16 * 16);
        REQUIRE(renderer.init(model, aligned, arenaBytes(model)) == Status::Ok);
    }
    aamtest::AlignedBytes bytes;
    Model model;
    std::vector<std::uint8_t> arena;
    Renderer renderer;
};

struct Image {
    Image(int w, int h, PixelFormat f, int extra_stride = 0)
        : pixels(std::size_t(w * bytesPerPixel(f) + extra_stride) * h, 0xAB)
    {
        frame = {pixels.data(), w, h, w * bytesPerPixel(f) + extra_stride, f};
    }
    const std::uint8_t* at(int x, int y) const
    {
        return pixels.data() + std::size_t(y) * frame.stride + std::size_t(x) * bytesPerPixel(frame.format);
    }
    std::vector<std::uint8_t> pixels;
    Frame frame;
};

// Reference point p lands on output pixel p.
Pose identity(const Model& m)
{
    return {1.0f, 0.0f, m.sections().anchor_x, m.sections().anchor_y};
}

int expected(int channel, int x, int y)
{
    const int v[3] = {40 + 8 * x, 200 - 8 * y, 100};
    return v[channel];
}

}  // namespace

TEST_CASE("identity pose at c = 0 reproduces the mean texture exactly", "[runtime][render]")
{
    for (int channels : {1, 3})
        for (bool blend : {false, true}) {
            Loaded l(aamtest::syntheticContent(channels, blend));
            Image img(16, 16, channels == 1 ? PixelFormat::Gray8 : PixelFormat::Rgb888);
            REQUIRE(l.renderer.render(nullptr, 0, identity(l.model), img.frame, {1, 2, 3}) == Status::Ok);
            // The mesh spans pixel centres 0..15; centres on its left and top edges are not drawn.
            CHECK(l.renderer.lastCoveredPixels() == 15 * 15);
            for (int y = 0; y < 16; ++y)
                for (int x = 0; x < 16; ++x)
                    for (int k = 0; k < channels; ++k) {
                        const int got = img.at(x, y)[k];
                        INFO("channels " << channels << " blend " << blend << " pixel " << x << "," << y << " channel " << k);
                        if (x == 0 || y == 0)
                            CHECK(got == (channels == 1 ? (77 * 1 + 150 * 2 + 29 * 3 + 128) >> 8 : k + 1));
                        else if (!blend)
                            CHECK(got == expected(k, x, y));
                        else if (x < 15)  // 1/4 of this sample, 3/4 of the one to its right
                            CHECK(std::abs(got - (expected(k, x, y) + 3 * expected(k, x + 1, y) + 2) / 4) <= 1);
                    }
        }
}

// The SIMD kernels against the portable code on the encodings the fixtures do not use: 16-bit
// means (their own AVX2 lane order), 16-bit texture codes, grey and colour, dense and blended.
TEST_CASE("the SIMD kernels match the portable code for every basis and mean encoding", "[runtime][render]")
{
    for (int channels : {1, 3})
        for (bool blend : {false, true})
            for (int mean_bits : {8, 16})
                for (int texture_bits : {8, 16}) {
                    INFO("channels " << channels << ", blend " << blend << ", mean " << mean_bits << " bits, texture "
                                     << texture_bits << " bits");
                    aam::aamq::Content content = aamtest::syntheticContent(channels, blend, 29);
                    content.mean_bits = mean_bits;
                    if (mean_bits == 16)  // Q8, every fraction, so some sit right at a rounding edge
                        for (std::size_t i = 0; i < content.texture_mean.size(); ++i)
                            content.texture_mean[i] = std::uint16_t(content.texture_mean[i] * 256 + (i * 37) % 256);
                    content.texture_bits = texture_bits;
                    if (texture_bits == 16) {  // the same texture in finer codes
                        for (auto& v : content.texture_basis)
                            v *= 200;
                        for (auto& scale : content.texture_scale)
                            scale /= 200.0f;
                    }
                    Loaded l(content);
                    REQUIRE(l.model.textureMeanBits() == mean_bits);
                    REQUIRE(l.model.textureBasisBits() == texture_bits);
                    int frames = 0;
                    CHECK(aamtest::simdPathMismatches(l.model, Renderer::Simd::Widest, Renderer::Simd::None, &frames) == 0);
                    CHECK(aamtest::simdPathMismatches(l.model, Renderer::Simd::NoAvx512, Renderer::Simd::None, &frames) == 0);
                    CHECK(aamtest::simdPathMismatches(l.model, Renderer::Simd::NoAvx2, Renderer::Simd::None, &frames) == 0);
                    CHECK(frames > 100);
                }
}

TEST_CASE("texture mode, clamping at 3 sd and non-finite parameters", "[runtime][render]")
{
    Loaded l(aamtest::syntheticContent(3));
    auto render = [&](float c0, float c1) {
        Image img(16, 16, PixelFormat::Rgb888);
        const float c[2] = {c0, c1};
        REQUIRE(l.renderer.render(c, 2, identity(l.model), img.frame, {}) == Status::Ok);
        return img;
    };
    const Image base = render(0, 0);
    const Image one_sd = render(0, 1.5f);
    for (int y = 1; y < 16; ++y)
        for (int x = 1; x < 16; ++x)
            for (int k = 0; k < 3; ++k)
                CHECK(std::abs(one_sd.at(x, y)[k] - (base.at(x, y)[k] + 10)) <= 1);
    CHECK(render(0, 100.0f).pixels == render(0, 4.5f).pixels);  // clamped to +3 sd
    CHECK(render(0, -100.0f).pixels == render(0, -4.5f).pixels);
    CHECK(render(0, 100.0f).pixels != render(0, 3.0f).pixels);
    const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
    CHECK(render(nan, -inf).pixels == base.pixels);
    CHECK(l.renderer.lastNonFiniteParams() == 2);
    // A wider clamp lets 4 sd through; above 6 sd is refused.
    REQUIRE(l.renderer.setClampSd(4.0f) == Status::Ok);
    CHECK(render(0, 100.0f).pixels == render(0, 6.0f).pixels);
    CHECK(l.renderer.setClampSd(6.5f) == Status::BadOption);
    CHECK(l.renderer.setClampSd(0.0f) == Status::BadOption);
    CHECK(l.renderer.setClampSd(nan) == Status::BadOption);
}

TEST_CASE("the shape mode moves the centre point and keeps the outline", "[runtime][render]")
{
    Loaded l(aamtest::syntheticContent(1, false, 33));
    Image a(33, 33, PixelFormat::Gray8), b(33, 33, PixelFormat::Gray8);
    const float c[1] = {1.5f * 3};  // centre moves by (+6, +3)
    REQUIRE(l.renderer.render(nullptr, 0, identity(l.model), a.frame, {}) == Status::Ok);
    const auto covered = l.renderer.lastCoveredPixels();
    REQUIRE(l.renderer.render(c, 1, identity(l.model), b.frame, {}) == Status::Ok);
    CHECK(l.renderer.lastCoveredPixels() == covered);
    // The texture at the reference centre (16, 16) is drawn at (22, 19) now.
    CHECK(std::abs(int(b.at(22, 19)[0]) - int(a.at(16, 16)[0])) <= 1);
    // Texture grows left to right by 8 per pixel: right of the moved centre it is compressed.
    CHECK(int(b.at(24, 19)[0]) - int(b.at(22, 19)[0]) > 16);
    CHECK(b.pixels != a.pixels);
}

TEST_CASE("rotation by 90 degrees turns the face counter-clockwise on screen", "[runtime][render]")
{
    Loaded l(aamtest::syntheticContent(1, false, 17));  // anchor (8, 8)
    Image img(33, 33, PixelFormat::Gray8);
    const Pose pose{1.0f, float(M_PI / 2), 16.0f, 16.0f};
    REQUIRE(l.renderer.render(nullptr, 0, pose, img.frame, {}) == Status::Ok);
    // Reference (rx, ry) lands at (8 + ry, 24 - rx).
    for (int ry = 1; ry < 16; ++ry)
        for (int rx = 1; rx < 16; ++rx) {
            INFO(rx << "," << ry);
            CHECK(std::abs(int(img.at(8 + ry, 24 - rx)[0]) - expected(0, rx, ry)) <= 1);
        }
}

TEST_CASE("every pixel format encodes the same picture", "[runtime][render]")
{
    for (int channels : {1, 3}) {
        Loaded l(aamtest::syntheticContent(channels, false, 24));
        const float c[2] = {2.0f, -1.0f};
        const Pose pose = defaultPose(l.model, 40, 30);
        const Color bg{10, 120, 250};
        Image rgb(40, 30, PixelFormat::Rgb888);
        REQUIRE(l.renderer.render(c, 2, pose, rgb.frame, bg) == Status::Ok);
        for (PixelFormat f : {PixelFormat::Gray8, PixelFormat::Rgb565, PixelFormat::Rgb565Be, PixelFormat::Xrgb8888}) {
            Image img(40, 30, f, 5);  // a stride with 5 spare bytes a row
            REQUIRE(l.renderer.render(c, 2, pose, img.frame, bg) == Status::Ok);
            for (int y = 0; y < 30; ++y) {
                for (int k = 0; k < 5; ++k)  // the spare bytes are not touched
                    CHECK(img.at(0, y)[img.frame.width * bytesPerPixel(f) + k] == 0xAB);
                for (int x = 0; x < 40; ++x) {
                    const std::uint8_t* p = rgb.at(x, y);
                    const std::uint8_t* q = img.at(x, y);
                    const int v565 = ((p[0] >> 3) << 11) | ((p[1] >> 2) << 5) | (p[2] >> 3);
                    INFO(formatName(f) << " channels " << channels << " pixel " << x << "," << y);
                    switch (f) {
                    case PixelFormat::Gray8:
                        // Luma; for a grey model's pixels (v, v, v) that is v itself.
                        CHECK(q[0] == ((77 * p[0] + 150 * p[1] + 29 * p[2] + 128) >> 8));
                        break;
                    case PixelFormat::Rgb565: CHECK((q[0] | (q[1] << 8)) == v565); break;
                    case PixelFormat::Rgb565Be: CHECK(((q[0] << 8) | q[1]) == v565); break;
                    case PixelFormat::Xrgb8888:
                        CHECK((q[0] == p[2] && q[1] == p[1] && q[2] == p[0] && q[3] == 0xFF));
                        break;
                    default: break;
                    }
                }
            }
        }
    }
}

TEST_CASE("default pose fills the frame less the margin, centred", "[runtime][render]")
{
    Loaded l(aamtest::syntheticContent(1, false, 16));
    for (auto [w, h] : {std::pair{100, 100}, std::pair{120, 80}}) {
        Image img(w, h, PixelFormat::Gray8);
        REQUIRE(l.renderer.render(nullptr, 0, defaultPose(l.model, w, h), img.frame, {}) == Status::Ok);
        int x0 = w, x1 = -1, y0 = h, y1 = -1;
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x)
                if (img.at(x, y)[0] != 0)
                    x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, y), y1 = std::max(y1, y);
        const int margin = int(0.05 * std::min(w, h));
        INFO(w << "x" << h << ": drawn " << x0 << ".." << x1 << " x " << y0 << ".." << y1);
        // The square face: the smaller side decides, the other is centred.
        CHECK(std::abs(y0 - margin) <= 1);
        CHECK(std::abs((h - 1 - y1) - margin) <= 1);
        CHECK(std::abs(x0 - (w - 1 - x1)) <= 1);
    }
}

TEST_CASE("far-away and huge poses are clipped, never crash", "[runtime][render]")
{
    Loaded l(aamtest::syntheticContent(3));
    Image img(64, 48, PixelFormat::Rgb565);
    REQUIRE(l.renderer.render(nullptr, 0, {1.0f, 0.0f, 9e5f, -9e5f}, img.frame, {}) == Status::Ok);
    CHECK(l.renderer.lastCoveredPixels() == 0);
    REQUIRE(l.renderer.render(nullptr, 0, {9000.0f, 0.3f, 32.0f, 24.0f}, img.frame, {}) == Status::Ok);
    CHECK(l.renderer.lastCoveredPixels() == 64 * 48);  // the face fills the frame
    REQUIRE(l.renderer.render(nullptr, 0, {1e-4f, 0.0f, 32.0f, 24.0f}, img.frame, {}) == Status::Ok);
    CHECK(l.renderer.lastCoveredPixels() <= 1);
    REQUIRE(l.renderer.render(nullptr, 0, {-2.0f, 1.0f, 32.0f, 24.0f}, img.frame, {}) == Status::Ok);  // mirrored
    CHECK(l.renderer.lastCoveredPixels() > 500);
}

TEST_CASE("bad arguments get their status", "[runtime][render]")
{
    Loaded l(aamtest::syntheticContent(3));
    Image img(16, 16, PixelFormat::Rgb888);
    const float c[3] = {0, 0, 0};
    const Pose pose = identity(l.model);
    CHECK(l.renderer.render(c, 3, pose, img.frame, {}) == Status::BadParams);
    CHECK(l.renderer.render(nullptr, 2, pose, img.frame, {}) == Status::BadParams);
    CHECK(l.renderer.render(c, -1, pose, img.frame, {}) == Status::BadParams);
    Frame bad = img.frame;
    bad.pixels = nullptr;
    CHECK(l.renderer.render(c, 2, pose, bad, {}) == Status::BadFrame);
    bad = img.frame;
    bad.stride = 47;
    CHECK(l.renderer.render(c, 2, pose, bad, {}) == Status::BadFrame);
    bad = img.frame;
    bad.width = 0;
    CHECK(l.renderer.render(c, 2, pose, bad, {}) == Status::BadFrame);
    bad = img.frame;
    bad.format = PixelFormat(77);
    CHECK(l.renderer.render(c, 2, pose, bad, {}) == Status::BadFrame);
    Pose p = pose;
    p.rotation = std::numeric_limits<float>::infinity();
    CHECK(l.renderer.render(c, 2, p, img.frame, {}) == Status::BadPose);
    p = pose;
    p.scale = 1e6f;
    CHECK(l.renderer.render(c, 2, p, img.frame, {}) == Status::BadPose);

    Renderer fresh;
    CHECK(fresh.render(c, 2, pose, img.frame, {}) == Status::NotLoaded);
    alignas(16) static std::uint8_t small[64];
    CHECK(fresh.init(l.model, small, sizeof small) == Status::ArenaTooSmall);
    CHECK(fresh.init(l.model, small + 1, sizeof small - 1) == Status::BufferMisaligned);
    Model unloaded;
    CHECK(fresh.init(unloaded, small, sizeof small) == Status::NotLoaded);
    CHECK(arenaBytes(unloaded) == 0);

    PixelFormat f;
    CHECK(parseFormat("rgb565be", &f));
    CHECK(f == PixelFormat::Rgb565Be);
    CHECK_FALSE(parseFormat("rgb", &f));
}

// ---- the head at a 3D pose (HEAD_3D) ----------------------------------------------------------

namespace {

constexpr float kPi = 3.14159265358979f;

struct Placed {
    float x = 0, y = 0;
};

Placed placed(const Renderer& renderer, int point)
{
    Placed p;
    REQUIRE(renderer.placedPoint(point, &p.x, &p.y));
    return p;
}

}  // namespace

TEST_CASE("head pose: straight on, the turned render of a face at the reference pose is the 2D render", "[runtime][render][head]")
{
    for (int channels : {1, 3}) {
        aam::aamq::Content content = aamtest::syntheticContent(channels, channels == 3, 24);
        aamtest::addSyntheticHead(content);
        Loaded l(content);
        REQUIRE(l.model.hasHead3d());
        const float c[2] = {1.5f, -1.0f};
        Image flat(40, 36, PixelFormat::Rgb888), turned(40, 36, PixelFormat::Rgb888);
        const Pose pose = defaultPose(l.model, 40, 36);
        const HeadPose straight;
        REQUIRE(l.renderer.render(c, 2, pose, flat.frame, {9, 9, 9}) == Status::Ok);
        REQUIRE(l.renderer.render(c, 2, pose, turned.frame, {9, 9, 9}, nullptr, &straight) == Status::Ok);
        CHECK(l.renderer.lastCulledTriangles() == 0);
        CHECK(flat.pixels == turned.pixels);
    }
}

TEST_CASE("head pose: yaw, pitch and roll move the nearer centre the way docs/pose3d.md says", "[runtime][render][head]")
{
    aam::aamq::Content content = aamtest::syntheticContent(1, false, 24);
    aamtest::addSyntheticHead(content, 4.0f);
    Loaded l(content);
    Image image(64, 64, PixelFormat::Gray8);
    const Pose pose = defaultPose(l.model, 64, 64);
    const float c[2] = {0.0f, 0.0f};
    auto centreAt = [&](HeadPose head) {
        REQUIRE(l.renderer.render(c, 2, pose, image.frame, {}, nullptr, &head) == Status::Ok);
        return placed(l.renderer, 4);
    };
    const Placed front = centreAt({});
    // The centre stands 4 - 0.8 pixels in front of the pivot (the mean depth), so a turn by a
    // moves it by 3.2 sin(a) reference pixels: to the image's right for a positive yaw, down for
    // a positive pitch (the chin down); a roll turns the face about it.
    const float a = 30.0f * kPi / 180.0f, lever = 3.2f * std::sin(a) * pose.scale;
    const Placed yawed = centreAt({a, 0, 0});
    CHECK(yawed.x - front.x == Approx(lever).margin(1.0 / 128));
    CHECK(yawed.y == Approx(front.y).margin(1.0 / 128));
    const Placed pitched = centreAt({0, a, 0});
    CHECK(pitched.y - front.y == Approx(lever).margin(1.0 / 128));
    CHECK(pitched.x == Approx(front.x).margin(1.0 / 128));
    // Roll: the top-right corner (point 1) goes to where the top-left one (point 0) was, a
    // quarter turn counter-clockwise on screen.
    const HeadPose quarter{0, 0, kPi / 2}, straight{};
    REQUIRE(l.renderer.render(c, 2, pose, image.frame, {}, nullptr, &straight) == Status::Ok);
    const Placed top_left = placed(l.renderer, 0);
    REQUIRE(l.renderer.render(c, 2, pose, image.frame, {}, nullptr, &quarter) == Status::Ok);
    const Placed turned = placed(l.renderer, 1);
    CHECK(turned.x == Approx(top_left.x).margin(1.0 / 128));
    CHECK(turned.y == Approx(top_left.y).margin(1.0 / 128));
    // Mode 0 brings the centre 1.5 pixels nearer at c0 = 1.5 (1 sd) and moves it (+2, +1) in 2D.
    const float nearer[2] = {1.5f, 0.0f};
    HeadPose yaw{a, 0, 0};
    REQUIRE(l.renderer.render(nearer, 2, pose, image.frame, {}, nullptr, &yaw) == Status::Ok);
    const Placed deeper = placed(l.renderer, 4);
    // x = cos(a) dx - sin(a) (z - pivot): dx = 2, z - pivot = -4 - 1.5 + 0.8.
    const float expected_x = front.x + pose.scale * (std::cos(a) * 2.0f + std::sin(a) * 4.7f);
    CHECK(deeper.x == Approx(expected_x).margin(1.0 / 64));
}

TEST_CASE("head pose: a side turned away is culled, the reference pose is undone, bad poses are refused", "[runtime][render][head]")
{
    aam::aamq::Content content = aamtest::syntheticContent(3, false, 24);
    aamtest::addSyntheticHead(content, 4.0f, 20.0f * kPi / 180.0f);
    Loaded l(content);
    Image image(64, 64, PixelFormat::Rgb888);
    const Pose pose = defaultPose(l.model, 64, 64);
    const float c[2] = {0.0f, 0.0f};

    const HeadPose reference = referenceHeadPose(l.model);
    CHECK(reference.yaw == Approx(20.0f * kPi / 180.0f).margin(1e-5));
    CHECK(reference.pitch == Approx(0.0f).margin(1e-5));
    CHECK(reference.roll == Approx(0.0f).margin(1e-5));
    // At its reference pose the face is drawn as the 2D render draws it (all but rounding).
    Image flat(64, 64, PixelFormat::Rgb888);
    REQUIRE(l.renderer.render(c, 2, pose, flat.frame, {}) == Status::Ok);
    const Placed flat_centre = placed(l.renderer, 4);
    REQUIRE(l.renderer.render(c, 2, pose, image.frame, {}, nullptr, &reference) == Status::Ok);
    const Placed same = placed(l.renderer, 4);
    CHECK(same.x == Approx(flat_centre.x).margin(1.0 / 128));
    // Straight at the camera, the centre swings back left by 3.2 sin(20 degrees).
    const HeadPose straight{};
    REQUIRE(l.renderer.render(c, 2, pose, image.frame, {}, nullptr, &straight) == Status::Ok);
    const float swing = flat_centre.x - placed(l.renderer, 4).x;
    CHECK(swing == Approx(3.2f * std::sin(20.0f * kPi / 180.0f) * pose.scale).margin(1.0 / 64));
    // c seen at another pose than the reference (an avatar stream's angles): shown as seen, the
    // 2D face; seen at the reference, the same as above; seen straight on and shown at the
    // reference, the centre swings the other way.
    const HeadPose turned{0.3f, -0.1f, 0.05f};
    REQUIRE(l.renderer.render(c, 2, pose, image.frame, {}, nullptr, turned, turned) == Status::Ok);
    CHECK(placed(l.renderer, 4).x == Approx(flat_centre.x).margin(1.0 / 128));
    CHECK(placed(l.renderer, 4).y == Approx(flat_centre.y).margin(1.0 / 128));
    REQUIRE(l.renderer.render(c, 2, pose, image.frame, {}, nullptr, straight, reference) == Status::Ok);
    CHECK(flat_centre.x - placed(l.renderer, 4).x == Approx(swing).margin(1.0 / 128));
    REQUIRE(l.renderer.render(c, 2, pose, image.frame, {}, nullptr, reference, straight) == Status::Ok);
    CHECK(placed(l.renderer, 4).x - flat_centre.x == Approx(swing).margin(1.0 / 64));

    // A steep pyramid turned far to the image's right: its right side (points 1, 2, 4) faces
    // away (the centre passes the right corners past atan(11.5 / 12), 44 degrees), the others not.
    aam::aamq::Content steep = aamtest::syntheticContent(3, false, 24);
    aamtest::addSyntheticHead(steep, 12.0f);
    Loaded s(steep);
    const HeadPose far_right{70.0f * kPi / 180.0f, 0, 0};
    REQUIRE(s.renderer.render(c, 2, pose, image.frame, {}, nullptr, &far_right) == Status::Ok);
    CHECK(s.renderer.lastCulledTriangles() == 1);
    const std::uint32_t covered = s.renderer.lastCoveredPixels();
    REQUIRE(s.renderer.render(c, 2, pose, image.frame, {}, nullptr, &straight) == Status::Ok);
    CHECK(s.renderer.lastCulledTriangles() == 0);
    CHECK(covered < s.renderer.lastCoveredPixels());

    for (HeadPose bad : {HeadPose{std::nanf(""), 0, 0}, HeadPose{0, INFINITY, 0}, HeadPose{0, 0, 7.0f}}) {
        CHECK(l.renderer.render(c, 2, pose, image.frame, {}, nullptr, &bad) == Status::BadPose);
        CHECK(l.renderer.render(c, 2, pose, image.frame, {}, nullptr, straight, bad) == Status::BadPose);
    }
    // A model without HEAD_3D has no head to turn; its 2D render is as always.
    Loaded flat_model(aamtest::syntheticContent(3, false, 24));
    CHECK_FALSE(flat_model.model.hasHead3d());
    CHECK(flat_model.renderer.render(c, 2, pose, image.frame, {}, nullptr, &far_right) == Status::NoHead3d);
    CHECK(flat_model.renderer.render(c, 2, pose, image.frame, {}, nullptr, far_right, straight) == Status::NoHead3d);
    CHECK(flat_model.renderer.render(c, 2, pose, image.frame, {}, nullptr, nullptr) == Status::Ok);
    CHECK(arenaBytes(l.model) > arenaBytes(flat_model.model));
    CHECK(l.renderer.arenaUsed() == arenaBytes(l.model));
}
