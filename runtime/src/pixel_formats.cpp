// The frame formats: their names, sizes and the background fill.
#include "pixel_formats.h"

#include "render_stages.h"

#include <cstring>

namespace aamrt {

namespace detail {

namespace {

template <PixelFormat F>
void fillBackground(const Frame& frame, Color bg)
{
    std::uint8_t pixel[4];
    putPixel<F>(pixel, bg.r, bg.g, bg.b);
    std::uint8_t* first = frame.pixels;
    for (int x = 0; x < frame.width; ++x)
        for (int k = 0; k < bpp<F>(); ++k)
            first[x * bpp<F>() + k] = pixel[k];
    const std::size_t row_bytes = std::size_t(frame.width) * bpp<F>();
    for (int y = 1; y < frame.height; ++y)
        std::memcpy(frame.pixels + std::size_t(y) * frame.stride, first, row_bytes);
}

}  // namespace

void fillBackground(const Frame& frame, Color bg)
{
    switch (frame.format) {
    case PixelFormat::Gray8: return fillBackground<PixelFormat::Gray8>(frame, bg);
    case PixelFormat::Rgb888: return fillBackground<PixelFormat::Rgb888>(frame, bg);
    case PixelFormat::Rgb565: return fillBackground<PixelFormat::Rgb565>(frame, bg);
    case PixelFormat::Rgb565Be: return fillBackground<PixelFormat::Rgb565Be>(frame, bg);
    case PixelFormat::Xrgb8888: return fillBackground<PixelFormat::Xrgb8888>(frame, bg);
    }
}

}  // namespace detail

int bytesPerPixel(PixelFormat format)
{
    switch (format) {
    case PixelFormat::Gray8: return 1;
    case PixelFormat::Rgb888: return 3;
    case PixelFormat::Rgb565:
    case PixelFormat::Rgb565Be: return 2;
    case PixelFormat::Xrgb8888: return 4;
    }
    return 0;
}

const char* formatName(PixelFormat format)
{
    switch (format) {
    case PixelFormat::Gray8: return "gray8";
    case PixelFormat::Rgb888: return "rgb888";
    case PixelFormat::Rgb565: return "rgb565";
    case PixelFormat::Rgb565Be: return "rgb565be";
    case PixelFormat::Xrgb8888: return "xrgb8888";
    }
    return "unknown";
}

bool parseFormat(const char* name, PixelFormat* format)
{
    const PixelFormat all[] = {PixelFormat::Gray8, PixelFormat::Rgb888, PixelFormat::Rgb565, PixelFormat::Rgb565Be,
                               PixelFormat::Xrgb8888};
    for (PixelFormat f : all)
        if (name && std::strcmp(name, formatName(f)) == 0) {
            *format = f;
            return true;
        }
    return false;
}

}  // namespace aamrt
