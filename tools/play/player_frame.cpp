#include "player_frame.h"

#include <cstring>

namespace aam::player {

bool frameIsValid(const Frame& frame)
{
    return frame.pixels != nullptr && frame.width > 0 && frame.height > 0 &&
           bytesPerPixel(frame.format) > 0 &&
           frame.stride >= frame.width * bytesPerPixel(frame.format);
}

Rgb readPixel(const Frame& frame, int x, int y)
{
    const uint8_t* p = frame.pixels + static_cast<ptrdiff_t>(y) * frame.stride +
                       x * bytesPerPixel(frame.format);
    switch (frame.format) {
    case PixelFormat::Gray8: return {p[0], p[0], p[0]};
    case PixelFormat::Rgb888: return {p[0], p[1], p[2]};
    case PixelFormat::Rgb565:
    case PixelFormat::Rgb565Be: {
        unsigned word = frame.format == PixelFormat::Rgb565 ? (p[0] | p[1] << 8) : (p[1] | p[0] << 8);
        unsigned r = word >> 11, g = (word >> 5) & 63, b = word & 31;
        return {uint8_t(r << 3 | r >> 2), uint8_t(g << 2 | g >> 4), uint8_t(b << 3 | b >> 2)};
    }
    case PixelFormat::Xrgb8888: return {p[2], p[1], p[0]};
    }
    return {0, 0, 0};
}

void writePixel(const Frame& frame, int x, int y, Rgb c)
{
    uint8_t* p = frame.pixels + static_cast<ptrdiff_t>(y) * frame.stride +
                 x * bytesPerPixel(frame.format);
    switch (frame.format) {
    case PixelFormat::Gray8:
        // ITU-R BT.601 luma in integers.
        p[0] = uint8_t((77 * c.r + 150 * c.g + 29 * c.b + 128) >> 8);
        break;
    case PixelFormat::Rgb888: p[0] = c.r; p[1] = c.g; p[2] = c.b; break;
    case PixelFormat::Rgb565:
    case PixelFormat::Rgb565Be: {
        unsigned word = (c.r >> 3) << 11 | (c.g >> 2) << 5 | c.b >> 3;
        uint8_t lo = uint8_t(word), hi = uint8_t(word >> 8);
        if (frame.format == PixelFormat::Rgb565) { p[0] = lo; p[1] = hi; }
        else { p[0] = hi; p[1] = lo; }
        break;
    }
    case PixelFormat::Xrgb8888: p[0] = c.b; p[1] = c.g; p[2] = c.r; p[3] = 0; break;
    }
}

void fillFrame(const Frame& frame, Rgb colour)
{
    for (int y = 0; y < frame.height; ++y)
        for (int x = 0; x < frame.width; ++x)
            writePixel(frame, x, y, colour);
}

}  // namespace aam::player
