// The picture the player hands to its outputs: a caller-owned pixel buffer. The runtime renders
// into it; displays convert it to their own layout. The player never allocates or frees it.
#pragma once

#include "aamrt/renderer.h"

#include <cstddef>
#include <cstdint>

namespace aam::player {

// The runtime's Frame and PixelFormat (runtime/include/aamrt/renderer.h, where the byte layouts
// are described): one definition for the renderer that fills a frame and the displays that show
// it, so aam-play hands frames between them without converting anything.
using PixelFormat = aamrt::PixelFormat;
using Frame = aamrt::Frame;
using aamrt::bytesPerPixel;
// "gray8", "rgb888", "rgb565", "rgb565be", "xrgb8888"; false when unknown.
inline bool parsePixelFormat(const char* name, PixelFormat* format) { return aamrt::parseFormat(name, format); }
inline const char* pixelFormatName(PixelFormat format) { return aamrt::formatName(format); }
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
