// How a display's memory holds pixels (what FBIOGET_VSCREENINFO/FSCREENINFO report, or a DRM
// dumb buffer's format), and the conversion of a Frame into it with rotation and byte swap.
#pragma once

#include "player_diagnostic.h"
#include "player_frame.h"

#include <cstdint>

namespace aam::player {

struct ChannelField {
    uint8_t offset = 0;  // lowest bit of the channel in the pixel word
    uint8_t length = 0;  // bits
};

struct ScreenLayout {
    int width = 0;        // visible pixels per row of the display memory (xres)
    int height = 0;       // visible rows (yres)
    int bitsPerPixel = 0;  // 16 or 32
    int lineLength = 0;   // bytes per row (may exceed width * bytes per pixel)
    ChannelField red, green, blue;
    bool byteSwap = false;  // store each pixel word with its bytes reversed
    int rotation = 0;       // 0, 90, 180, 270: the frame is turned this far clockwise
};

// Standard channel layouts: RGB565 (r 11/5, g 5/6, b 0/5) and XRGB8888 (r 16/8, g 8/8, b 0/8).
ScreenLayout rgb565Layout(int width, int height);
ScreenLayout xrgb8888Layout(int width, int height);

// Checks sizes, depth, channel fields and rotation; says what is wrong.
int validateLayout(const ScreenLayout& layout, Diagnostic& diag);

// The size of frame the layout takes: width x height, swapped for 90 and 270.
int logicalWidth(const ScreenLayout& layout);
int logicalHeight(const ScreenLayout& layout);

// The frame format whose bytes equal the display's (so a renderer can draw in it directly), or
// false when the display has a layout no frame format matches.
bool matchingFrameFormat(const ScreenLayout& layout, PixelFormat* format);

// Writes the frame into display memory (lineLength * height bytes). The frame must be
// logicalWidth x logicalHeight; any frame format is converted. Returns -EINVAL otherwise.
// No allocation; rows of the display are written in order (kind to uncached memory).
int blitToScreen(const Frame& frame, const ScreenLayout& layout, uint8_t* screen);
// Fills display memory with one colour.
void fillScreen(const ScreenLayout& layout, uint8_t* screen, Rgb colour);
// One colour packed the way the display stores it (before any byte swap).
uint32_t packPixel(const ScreenLayout& layout, Rgb colour);

}  // namespace aam::player
