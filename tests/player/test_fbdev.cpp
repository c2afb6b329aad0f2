// Framebuffer output against a file-backed fake framebuffer: every source format, display
// layout (RGB565, vfb's BGR565, XRGB8888, XBGR8888), byte order and rotation; the pixels are read
// back from the file and compared with what the test computes from the frame on its own.
#include "fbdev_display.h"
#include "test_helpers.h"

#include <catch2/catch.hpp>

#include <cstring>
#include <random>
#include <vector>

using namespace aam::player;
using aam::player::test::TempDir;

namespace {

struct Colour {
    int r, g, b;
};

// A frame of w x h with random colours, encoded by the test itself; `colours` holds what
// each pixel means after the frame format's own quantisation (what a display can show).
struct TestFrame {
    std::vector<uint8_t> bytes;
    std::vector<Colour> colours;
    Frame frame;
};

TestFrame makeFrame(int w, int h, PixelFormat format, unsigned seed)
{
    TestFrame t;
    const int bpp = format == PixelFormat::Gray8 ? 1 : format == PixelFormat::Rgb888 ? 3
                    : format == PixelFormat::Xrgb8888                               ? 4
                                                                                    : 2;
    const int stride = w * bpp + 8;  // padding at the end of each row
    t.bytes.assign(size_t(stride) * h, 0xEE);
    std::mt19937 random(seed);
    for (int y = 0; y < h; ++y) {
        for (int x = 0; x < w; ++x) {
            int r = int(random() & 255), g = int(random() & 255), b = int(random() & 255);
            uint8_t* p = t.bytes.data() + y * stride + x * bpp;
            Colour meaning{r, g, b};
            switch (format) {
            case PixelFormat::Gray8: p[0] = uint8_t(g); meaning = {g, g, g}; break;
            case PixelFormat::Rgb888: p[0] = uint8_t(r); p[1] = uint8_t(g); p[2] = uint8_t(b); break;
            case PixelFormat::Xrgb8888: p[0] = uint8_t(b); p[1] = uint8_t(g); p[2] = uint8_t(r); p[3] = 0x55; break;
            case PixelFormat::Rgb565:
            case PixelFormat::Rgb565Be: {
                int r5 = r >> 3, g6 = g >> 2, b5 = b >> 3;
                unsigned word = unsigned(r5 << 11 | g6 << 5 | b5);
                if (format == PixelFormat::Rgb565) { p[0] = uint8_t(word); p[1] = uint8_t(word >> 8); }
                else { p[0] = uint8_t(word >> 8); p[1] = uint8_t(word); }
                // Widened by bit replication, as a display would show it.
                meaning = {r5 << 3 | r5 >> 2, g6 << 2 | g6 >> 4, b5 << 3 | b5 >> 2};
                break;
            }
            }
            t.colours.push_back(meaning);
        }
    }
    t.frame.pixels = t.bytes.data();
    t.frame.width = w;
    t.frame.height = h;
    t.frame.stride = stride;
    t.frame.format = format;
    return t;
}

struct Layout {
    const char* name;
    int bpp;
    int ro, rl, go, gl, bo, bl;
};

constexpr Layout kLayouts[] = {
    {"RGB565", 16, 11, 5, 5, 6, 0, 5},
    {"BGR565 (vfb)", 16, 0, 5, 5, 6, 11, 5},
    {"XRGB8888", 32, 16, 8, 8, 8, 0, 8},
    {"XBGR8888", 32, 0, 8, 8, 8, 16, 8},
};

uint32_t expectedWord(const Layout& l, Colour c, bool swap)
{
    uint32_t word = uint32_t(c.r >> (8 - l.rl)) << l.ro | uint32_t(c.g >> (8 - l.gl)) << l.go |
                    uint32_t(c.b >> (8 - l.bl)) << l.bo;
    if (swap)
        word = l.bpp == 16 ? ((word & 0xFF) << 8 | word >> 8) : __builtin_bswap32(word);
    return word;
}

uint32_t wordAt(const std::vector<uint8_t>& file, size_t offset, int bpp)
{
    // Display memory is little-endian words on the boards and on this machine.
    return bpp == 16 ? uint32_t(file[offset] | file[offset + 1] << 8)
                     : uint32_t(file[offset] | file[offset + 1] << 8 | file[offset + 2] << 16 |
                                uint32_t(file[offset + 3]) << 24);
}

// The frame pixel shown at display pixel (px, py) for a clockwise rotation.
void sourceOf(int rotation, int px, int py, int w, int h, int* fx, int* fy)
{
    switch (rotation) {
    case 90: *fx = py; *fy = h - 1 - px; break;
    case 180: *fx = w - 1 - px; *fy = h - 1 - py; break;
    case 270: *fx = w - 1 - py; *fy = px; break;
    default: *fx = px; *fy = py; break;
    }
}

}  // namespace

TEST_CASE("fbdev: a fake framebuffer file shows every format, layout, byte order and rotation")
{
    TempDir dir;
    const int displayW = 24, displayH = 16;  // not square, so rotations are distinguishable
    const PixelFormat formats[] = {PixelFormat::Gray8, PixelFormat::Rgb888, PixelFormat::Rgb565,
                                   PixelFormat::Rgb565Be, PixelFormat::Xrgb8888};
    unsigned seed = 1;
    for (const Layout& l : kLayouts) {
        for (int rotation : {0, 90, 180, 270}) {
            for (bool swap : {false, true}) {
                for (PixelFormat format : formats) {
                    INFO(l.name << " rotation " << rotation << " swap " << swap << " from "
                                << pixelFormatName(format));
                    std::string path = dir.file("fb" + std::to_string(seed));
                    FbdevSettings s;
                    s.path = path.c_str();
                    s.haveFileLayout = true;
                    s.fileLayout.width = displayW;
                    s.fileLayout.height = displayH;
                    s.fileLayout.bitsPerPixel = l.bpp;
                    s.fileLayout.lineLength = displayW * l.bpp / 8 + 12;  // padded lines
                    s.fileLayout.red = {uint8_t(l.ro), uint8_t(l.rl)};
                    s.fileLayout.green = {uint8_t(l.go), uint8_t(l.gl)};
                    s.fileLayout.blue = {uint8_t(l.bo), uint8_t(l.bl)};
                    s.rotation = rotation;
                    s.byteSwap = swap;
                    FbdevDisplay display;
                    Diagnostic diag;
                    REQUIRE(display.open(s, diag) == 0);
                    CHECK_FALSE(display.isDevice());
                    const int w = display.frameWidth(), h = display.frameHeight();
                    CHECK(w == (rotation % 180 ? displayH : displayW));
                    CHECK(h == (rotation % 180 ? displayW : displayH));
                    TestFrame t = makeFrame(w, h, format, seed++);
                    REQUIRE(display.present(t.frame, diag) == 0);
                    display.close();

                    std::vector<uint8_t> file = aam::player::test::readBytes(path);
                    REQUIRE(file.size() == size_t(s.fileLayout.lineLength) * displayH);
                    // Bits outside the colour channels (the X of XRGB) carry nothing: not compared.
                    const uint32_t channels = expectedWord(l, {255, 255, 255}, swap);
                    int mismatches = 0;
                    for (int py = 0; py < displayH; ++py) {
                        for (int px = 0; px < displayW; ++px) {
                            int fx, fy;
                            sourceOf(rotation, px, py, w, h, &fx, &fy);
                            uint32_t want = expectedWord(l, t.colours[size_t(fy * w + fx)], swap);
                            uint32_t got = wordAt(file, size_t(py) * s.fileLayout.lineLength + px * l.bpp / 8, l.bpp);
                            mismatches += want != (got & channels);
                        }
                    }
                    CHECK(mismatches == 0);
                }
            }
        }
    }
}

TEST_CASE("fbdev: the preferred frame format matches the display bytes when there is one")
{
    TempDir dir;
    std::string path = dir.file("fb");
    FbdevSettings s;
    s.path = path.c_str();
    s.haveFileLayout = true;
    s.fileLayout = rgb565Layout(8, 4);
    FbdevDisplay display;
    Diagnostic diag;
    REQUIRE(display.open(s, diag) == 0);
    CHECK(display.preferredFormat() == PixelFormat::Rgb565);
    s.byteSwap = true;
    REQUIRE(display.open(s, diag) == 0);
    CHECK(display.preferredFormat() == PixelFormat::Rgb565Be);
    s.fileLayout = xrgb8888Layout(8, 4);
    s.byteSwap = false;
    REQUIRE(display.open(s, diag) == 0);
    CHECK(display.preferredFormat() == PixelFormat::Xrgb8888);
    s.rotation = 90;
    REQUIRE(display.open(s, diag) == 0);
    CHECK(display.preferredFormat() == PixelFormat::Rgb888);  // rotation converts anyway
}

TEST_CASE("fbdev: clear fills the screen, bad frames and files are clear errors")
{
    TempDir dir;
    std::string path = dir.file("fb");
    FbdevSettings s;
    s.path = path.c_str();
    s.haveFileLayout = true;
    s.fileLayout = rgb565Layout(4, 2);
    FbdevDisplay display;
    Diagnostic diag;
    REQUIRE(display.open(s, diag) == 0);
    REQUIRE(display.clear({255, 0, 0}, diag) == 0);
    std::vector<uint8_t> file = aam::player::test::readBytes(path);
    REQUIRE(file.size() == 16);
    for (size_t i = 0; i < file.size(); i += 2)
        CHECK((file[i] | file[i + 1] << 8) == 0xF800);

    std::vector<uint8_t> pixels(3 * 5 * 2);
    Frame wrong{pixels.data(), 5, 2, 15, PixelFormat::Rgb888};
    CHECK(display.present(wrong, diag) == -EINVAL);
    CHECK(std::string(diag.text) == path + ": frame 5x2 does not fit the display's 4x2");

    // A regular file without a layout: the ioctls fail and the message says what to do.
    FbdevSettings noLayout;
    std::string plain = dir.file("plain");
    aam::player::test::writeText(plain, "x");
    noLayout.path = plain.c_str();
    CHECK(display.open(noLayout, diag) == -ENOTTY);
    CHECK(std::string(diag.text).find("not a framebuffer device") != std::string::npos);
    CHECK(std::string(diag.text).find("fb-mode") != std::string::npos);

    FbdevSettings missing;
    std::string nowhere = dir.file("no/such/fb");
    missing.path = nowhere.c_str();
    CHECK(display.open(missing, diag) == -ENOENT);

    FbdevSettings badLayout = s;
    badLayout.fileLayout.bitsPerPixel = 24;
    CHECK(display.open(badLayout, diag) == -EINVAL);
    CHECK(std::string(diag.text) == path + ": display depth 24 bits per pixel not supported (16 or 32)");
}
