// The picture the player hands to its outputs: a caller-owned pixel buffer. The runtime renders
// into it; displays convert it to their own layout. The player never allocates or frees it.
#pragma once

#include <cstddef>
#include <cstdint>

namespace aam::player {

// Byte layouts in memory:
//   Gray8     one byte Y
//   Rgb888    bytes R, G, B
//   Rgb565    16-bit little-endian word, red in bits 11-15, green 5-10, blue 0-4
//   Rgb565Be  the same word stored big-endian (what many SPI panels take on the wire)
//   Xrgb8888  32-bit little-endian word 0xXXRRGGBB (bytes B, G, R, X; DRM's XRGB8888)
enum class PixelFormat : uint8_t { Gray8, Rgb888, Rgb565, Rgb565Be, Xrgb8888 };

struct Frame {
    uint8_t* pixels = nullptr;
    int width = 0;
    int height = 0;
    int stride = 0;  // bytes from one row to the next, at least width * bytesPerPixel(format)
    PixelFormat format = PixelFormat::Rgb888;
};

int bytesPerPixel(PixelFormat format);
// "gray8", "rgb888", "rgb565", "rgb565be", "xrgb8888"; false when unknown.
bool parsePixelFormat(const char* name, PixelFormat* format);
const char* pixelFormatName(PixelFormat format);
// True when pixels is set, the size is positive and the stride holds a row.
bool frameIsValid(const Frame& frame);

struct Rgb {
    uint8_t r, g, b;
};

// One pixel as 8-bit RGB (5/6-bit channels are widened by replicating their top bits).
Rgb readPixel(const Frame& frame, int x, int y);
void writePixel(const Frame& frame, int x, int y, Rgb colour);
// Fills the whole frame with one colour.
void fillFrame(const Frame& frame, Rgb colour);

}  // namespace aam::player
