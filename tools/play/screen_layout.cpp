#include "screen_layout.h"

#include <cerrno>
#include <cstring>

namespace aam::player {

ScreenLayout rgb565Layout(int width, int height)
{
    ScreenLayout layout;
    layout.width = width;
    layout.height = height;
    layout.bitsPerPixel = 16;
    layout.lineLength = width * 2;
    layout.red = {11, 5};
    layout.green = {5, 6};
    layout.blue = {0, 5};
    return layout;
}

ScreenLayout xrgb8888Layout(int width, int height)
{
    ScreenLayout layout;
    layout.width = width;
    layout.height = height;
    layout.bitsPerPixel = 32;
    layout.lineLength = width * 4;
    layout.red = {16, 8};
    layout.green = {8, 8};
    layout.blue = {0, 8};
    return layout;
}

int validateLayout(const ScreenLayout& l, Diagnostic& diag)
{
    if (l.width <= 0 || l.height <= 0 || l.width > 16384 || l.height > 16384)
        return diag.fail(-EINVAL, "display size %dx%d out of range", l.width, l.height);
    if (l.bitsPerPixel != 16 && l.bitsPerPixel != 32)
        return diag.fail(-EINVAL, "display depth %d bits per pixel not supported (16 or 32)",
                         l.bitsPerPixel);
    if (l.lineLength < l.width * (l.bitsPerPixel / 8))
        return diag.fail(-EINVAL, "display line length %d bytes is shorter than a row (%d x %d bits)",
                         l.lineLength, l.width, l.bitsPerPixel);
    const ChannelField* fields[] = {&l.red, &l.green, &l.blue};
    for (const ChannelField* f : fields) {
        if (f->length == 0 || f->length > 8 || f->offset + f->length > l.bitsPerPixel)
            return diag.fail(-EINVAL, "display channel field offset %d length %d does not fit %d bits",
                             f->offset, f->length, l.bitsPerPixel);
    }
    if (l.rotation != 0 && l.rotation != 90 && l.rotation != 180 && l.rotation != 270)
        return diag.fail(-EINVAL, "rotation %d is not 0, 90, 180 or 270", l.rotation);
    return 0;
}

int logicalWidth(const ScreenLayout& l) { return (l.rotation == 90 || l.rotation == 270) ? l.height : l.width; }
int logicalHeight(const ScreenLayout& l) { return (l.rotation == 90 || l.rotation == 270) ? l.width : l.height; }

bool matchingFrameFormat(const ScreenLayout& l, PixelFormat* format)
{
    auto is = [](ChannelField f, int offset, int length) { return f.offset == offset && f.length == length; };
    if (l.bitsPerPixel == 16 && is(l.red, 11, 5) && is(l.green, 5, 6) && is(l.blue, 0, 5)) {
        // Display memory is native (little-endian on the boards we build for) words.
        *format = l.byteSwap ? PixelFormat::Rgb565Be : PixelFormat::Rgb565;
        return true;
    }
    if (l.bitsPerPixel == 32 && !l.byteSwap && is(l.red, 16, 8) && is(l.green, 8, 8) && is(l.blue, 0, 8)) {
        *format = PixelFormat::Xrgb8888;
        return true;
    }
    return false;
}

namespace {

uint32_t packChannel(uint8_t value, ChannelField field)
{
    return uint32_t(value >> (8 - field.length)) << field.offset;
}

uint32_t swapBytes(uint32_t word, int bits)
{
    return bits == 16 ? uint32_t(uint16_t(word << 8 | word >> 8)) : __builtin_bswap32(word);
}

void storeWord(uint8_t* p, uint32_t word, int bits)
{
    // Display memory holds native-endian words.
    if (bits == 16) {
        uint16_t half = uint16_t(word);
        std::memcpy(p, &half, 2);
    } else {
        std::memcpy(p, &word, 4);
    }
}

}  // namespace

uint32_t packPixel(const ScreenLayout& l, Rgb c)
{
    return packChannel(c.r, l.red) | packChannel(c.g, l.green) | packChannel(c.b, l.blue);
}

namespace {

template <PixelFormat F>
inline Rgb decodePixel(const uint8_t* p)
{
    if constexpr (F == PixelFormat::Gray8) {
        return {p[0], p[0], p[0]};
    } else if constexpr (F == PixelFormat::Rgb888) {
        return {p[0], p[1], p[2]};
    } else if constexpr (F == PixelFormat::Xrgb8888) {
        return {p[2], p[1], p[0]};
    } else {
        unsigned word = F == PixelFormat::Rgb565 ? unsigned(p[0] | p[1] << 8) : unsigned(p[1] | p[0] << 8);
        unsigned r = word >> 11, g = (word >> 5) & 63, b = word & 31;
        return {uint8_t(r << 3 | r >> 2), uint8_t(g << 2 | g >> 4), uint8_t(b << 3 | b >> 2)};
    }
}

// Walks the display in memory order; the frame pixel of display pixel (px, py) is at
// base + px * stepX + py * stepY. The source format is a template parameter so the per-pixel
// loop has no switch.
template <PixelFormat F>
void convertRows(const uint8_t* base, ptrdiff_t stepX, ptrdiff_t stepY, const ScreenLayout& l, uint8_t* screen)
{
    const int outBytes = l.bitsPerPixel / 8;
    const int rShift = 8 - l.red.length, gShift = 8 - l.green.length, bShift = 8 - l.blue.length;
    for (int py = 0; py < l.height; ++py) {
        uint8_t* out = screen + ptrdiff_t(py) * l.lineLength;
        const uint8_t* src = base + py * stepY;
        for (int px = 0; px < l.width; ++px, src += stepX, out += outBytes) {
            Rgb c = decodePixel<F>(src);
            uint32_t word = uint32_t(c.r >> rShift) << l.red.offset | uint32_t(c.g >> gShift) << l.green.offset |
                            uint32_t(c.b >> bShift) << l.blue.offset;
            if (l.byteSwap)
                word = swapBytes(word, l.bitsPerPixel);
            storeWord(out, word, l.bitsPerPixel);
        }
    }
}

// The frame already holds display words: only the addressing differs (rotation).
void copyPixels(const uint8_t* base, ptrdiff_t stepX, ptrdiff_t stepY, const ScreenLayout& l, uint8_t* screen)
{
    const int outBytes = l.bitsPerPixel / 8;
    for (int py = 0; py < l.height; ++py) {
        uint8_t* out = screen + ptrdiff_t(py) * l.lineLength;
        const uint8_t* src = base + py * stepY;
        if (outBytes == 2) {
            for (int px = 0; px < l.width; ++px, src += stepX, out += 2)
                std::memcpy(out, src, 2);
        } else {
            for (int px = 0; px < l.width; ++px, src += stepX, out += 4)
                std::memcpy(out, src, 4);
        }
    }
}

}  // namespace

int blitToScreen(const Frame& frame, const ScreenLayout& l, uint8_t* screen)
{
    if (!frameIsValid(frame) || frame.width != logicalWidth(l) || frame.height != logicalHeight(l))
        return -EINVAL;
    const int bpp = bytesPerPixel(frame.format);
    const ptrdiff_t stride = frame.stride;
    const int w = frame.width, h = frame.height;
    // The source pixel of display pixel (px, py) is at base + px * stepX + py * stepY bytes.
    ptrdiff_t base = 0, stepX = bpp, stepY = stride;
    switch (l.rotation) {
    case 90: base = (h - 1) * stride; stepX = -stride; stepY = bpp; break;
    case 180: base = (h - 1) * stride + (w - 1) * bpp; stepX = -bpp; stepY = -stride; break;
    case 270: base = (w - 1) * bpp; stepX = stride; stepY = -bpp; break;
    default: break;
    }
    const uint8_t* origin = frame.pixels + base;
    PixelFormat native;
    if (matchingFrameFormat(l, &native) && native == frame.format) {
        if (l.rotation == 0) {
            for (int y = 0; y < l.height; ++y)
                std::memcpy(screen + ptrdiff_t(y) * l.lineLength, frame.pixels + y * stride,
                            size_t(l.width) * size_t(bpp));
        } else {
            copyPixels(origin, stepX, stepY, l, screen);
        }
        return 0;
    }
    switch (frame.format) {
    case PixelFormat::Gray8: convertRows<PixelFormat::Gray8>(origin, stepX, stepY, l, screen); break;
    case PixelFormat::Rgb888: convertRows<PixelFormat::Rgb888>(origin, stepX, stepY, l, screen); break;
    case PixelFormat::Rgb565: convertRows<PixelFormat::Rgb565>(origin, stepX, stepY, l, screen); break;
    case PixelFormat::Rgb565Be: convertRows<PixelFormat::Rgb565Be>(origin, stepX, stepY, l, screen); break;
    case PixelFormat::Xrgb8888: convertRows<PixelFormat::Xrgb8888>(origin, stepX, stepY, l, screen); break;
    }
    return 0;
}

void fillScreen(const ScreenLayout& l, uint8_t* screen, Rgb colour)
{
    uint32_t word = packPixel(l, colour);
    if (l.byteSwap)
        word = swapBytes(word, l.bitsPerPixel);
    const int outBytes = l.bitsPerPixel / 8;
    for (int py = 0; py < l.height; ++py) {
        uint8_t* out = screen + ptrdiff_t(py) * l.lineLength;
        for (int px = 0; px < l.width; ++px, out += outBytes)
            storeWord(out, word, l.bitsPerPixel);
    }
}

}  // namespace aam::player
