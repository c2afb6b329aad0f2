// How a pixel of each frame format is stored (docs/runtime.md, "Pixel formats"): the helpers
// the samplers of the triangle walk and the background fill write pixels with.
#pragma once

#include "aamrt/renderer.h"

#include <cstdint>

namespace aamrt::detail {

struct Rgb {
    std::uint32_t r, g, b;
};

inline std::uint8_t luma(std::uint32_t r, std::uint32_t g, std::uint32_t b)
{
    return std::uint8_t((77 * r + 150 * g + 29 * b + 128) >> 8);  // BT.601
}

template <PixelFormat F>
inline void putPixel(std::uint8_t* p, std::uint32_t r, std::uint32_t g, std::uint32_t b)
{
    if constexpr (F == PixelFormat::Gray8) {
        p[0] = luma(r, g, b);
    } else if constexpr (F == PixelFormat::Rgb888) {
        p[0] = std::uint8_t(r), p[1] = std::uint8_t(g), p[2] = std::uint8_t(b);
    } else if constexpr (F == PixelFormat::Rgb565 || F == PixelFormat::Rgb565Be) {
        const std::uint32_t v = ((r >> 3) << 11) | ((g >> 2) << 5) | (b >> 3);
        if constexpr (F == PixelFormat::Rgb565)
            p[0] = std::uint8_t(v), p[1] = std::uint8_t(v >> 8);
        else
            p[0] = std::uint8_t(v >> 8), p[1] = std::uint8_t(v);
    } else {
        p[0] = std::uint8_t(b), p[1] = std::uint8_t(g), p[2] = std::uint8_t(r), p[3] = 0xFF;
    }
}

// A pixel given as R | G << 8 | B << 16.
template <PixelFormat F>
inline void putRgb(std::uint8_t* p, std::uint32_t rgb)
{
    if constexpr (F == PixelFormat::Rgb565 || F == PixelFormat::Rgb565Be) {
        const std::uint32_t v = ((rgb << 8) & 0xF800) | ((rgb >> 5) & 0x07E0) | ((rgb >> 19) & 0x1F);
        if constexpr (F == PixelFormat::Rgb565)
            p[0] = std::uint8_t(v), p[1] = std::uint8_t(v >> 8);
        else
            p[0] = std::uint8_t(v >> 8), p[1] = std::uint8_t(v);
    } else {
        putPixel<F>(p, rgb & 0xFF, (rgb >> 8) & 0xFF, (rgb >> 16) & 0xFF);
    }
}

template <PixelFormat F>
inline void putGrey(std::uint8_t* p, std::uint32_t v)
{
    if constexpr (F == PixelFormat::Gray8)
        p[0] = std::uint8_t(v);
    else
        putPixel<F>(p, v, v, v);
}

template <PixelFormat F>
constexpr int bpp()
{
    return F == PixelFormat::Gray8 ? 1 : F == PixelFormat::Rgb888 ? 3 : F == PixelFormat::Xrgb8888 ? 4 : 2;
}

}  // namespace aamrt::detail
