// NEON forms of the span samplers for the board (aarch64 and armhf). Colour: four pixels a step,
// exactly the integers of bilinearWeights and lerpRgb's NEON step (so frames are bit-identical
// to the x86-64 and portable builds; scripts/ci/20-runtime-cross.sh compares them). What it
// saves over the per-pixel path: the four pixels' offsets and weights in one go in 32-bit lanes,
// and for RGB565 one pack and one 8-byte store per step. Included by triangle_walk.cpp inside its
// anonymous namespace, after the pixel helpers (bpp, putRgb of pixel_formats.h) it uses.
#pragma once

#if defined(__ARM_NEON) && !defined(__SSE2__)

// The four terms (p * w) >> 8 of one pixel, summed, rounded (+128) >> 8: R, G, B, X in the low
// 4 lanes. `lane` picks the pixel's weights out of the step's four (a constant for vmull_lane).
template <int lane>
inline uint16x4_t lerpNeon(const std::uint8_t* top, const std::uint8_t* bottom, uint16x4_t w00, uint16x4_t w01,
                           uint16x4_t w10, uint16x4_t w11)
{
    const uint16x8_t t = vmovl_u8(vld1_u8(top)), b = vmovl_u8(vld1_u8(bottom));  // left | right neighbour
    uint16x4_t sum = vshrn_n_u32(vmull_lane_u16(vget_low_u16(t), w00, lane), 8);
    sum = vadd_u16(sum, vshrn_n_u32(vmull_lane_u16(vget_high_u16(t), w01, lane), 8));
    sum = vadd_u16(sum, vshrn_n_u32(vmull_lane_u16(vget_low_u16(b), w10, lane), 8));
    sum = vadd_u16(sum, vshrn_n_u32(vmull_lane_u16(vget_high_u16(b), w11, lane), 8));
    return vshr_n_u16(vadd_u16(sum, vdup_n_u16(128)), 8);
}

template <PixelFormat F>
class ColourSpansNeon {
public:
    ColourSpansNeon(const std::uint8_t* reference, int padded_width, std::int32_t du, std::int32_t dv)
        // Offsets from the pixel at reference (0, 0), inside the one-pixel border.
        : origin_(reference + (std::size_t(padded_width) + 1) * 4), row_bytes_(std::size_t(padded_width) * 4),
          padded_width_(padded_width), du_(du), dv_(dv)
    {
    }

    // `count` pixels from 16.16 position (u, v), stepping (du, dv) a pixel; every position of the
    // span lies in [-1, W) x [-1, H) (the caller checked).
    void run(std::int32_t u, std::int32_t v, int count, std::uint8_t* out) const
    {
        const std::uint8_t* const top_row = origin_;  // locals: frame stores may alias members
        const std::uint8_t* const bottom_row = origin_ + row_bytes_;
        const int32x4_t index = {0, 1, 2, 3};
        // Lane k: u + k * du, wrapping as unsigned (lanes past the span's end are never loaded).
        uint32x4_t uq = vreinterpretq_u32_s32(vmlaq_n_s32(vdupq_n_s32(u), index, du_));
        uint32x4_t vq = vreinterpretq_u32_s32(vmlaq_n_s32(vdupq_n_s32(v), index, dv_));
        const uint32x4_t du4 = vdupq_n_u32(std::uint32_t(du_) * 4u), dv4 = vdupq_n_u32(std::uint32_t(dv_) * 4u);
        const uint32x4_t byte = vdupq_n_u32(0xFF), full = vdupq_n_u32(256);
        for (; count > 0; count -= 4, out += 4 * bpp<F>()) {
            // ((v >> 16) + 1) * padded_width + (u >> 16) + 1 from the border's corner = this from (0, 0).
            const int32x4_t offset = vmlaq_n_s32(vshrq_n_s32(vreinterpretq_s32_u32(uq), 16),
                                                 vshrq_n_s32(vreinterpretq_s32_u32(vq), 16), padded_width_);
            // bilinearWeights for four pixels: 8-bit fractions, w00 capped at 65535.
            const uint32x4_t fx = vandq_u32(vshrq_n_u32(uq, 8), byte), fy = vandq_u32(vshrq_n_u32(vq, 8), byte);
            const uint32x4_t gx = vsubq_u32(full, fx), gy = vsubq_u32(full, fy);
            uint32x4_t w00 = vmulq_u32(gx, gy);
            w00 = vsubq_u32(w00, vshrq_n_u32(w00, 16));
            const uint16x4_t a = vmovn_u32(w00), b = vmovn_u32(vmulq_u32(fx, gy));
            const uint16x4_t c = vmovn_u32(vmulq_u32(gx, fy)), d = vmovn_u32(vmulq_u32(fx, fy));
            uq = vaddq_u32(uq, du4);
            vq = vaddq_u32(vq, dv4);
            // Lanes past the span's end read the first pixel's neighbours (always inside).
            const std::ptrdiff_t o0 = std::ptrdiff_t(vgetq_lane_s32(offset, 0)) * 4;
            const std::ptrdiff_t o1 = count > 1 ? std::ptrdiff_t(vgetq_lane_s32(offset, 1)) * 4 : o0;
            const std::ptrdiff_t o2 = count > 2 ? std::ptrdiff_t(vgetq_lane_s32(offset, 2)) * 4 : o0;
            const std::ptrdiff_t o3 = count > 3 ? std::ptrdiff_t(vgetq_lane_s32(offset, 3)) * 4 : o0;
            const uint16x8_t first = vcombine_u16(lerpNeon<0>(top_row + o0, bottom_row + o0, a, b, c, d),
                                                  lerpNeon<1>(top_row + o1, bottom_row + o1, a, b, c, d));
            const uint16x8_t second = vcombine_u16(lerpNeon<2>(top_row + o2, bottom_row + o2, a, b, c, d),
                                                   lerpNeon<3>(top_row + o3, bottom_row + o3, a, b, c, d));
            store(first, second, count < 4 ? count : 4, out);
        }
    }

private:
    // R, G, B, X of pixels 0, 1 (first) and 2, 3 (second) in 16-bit lanes -> the frame.
    static void store(uint16x8_t first, uint16x8_t second, int count, std::uint8_t* out)
    {
        const uint32x4_t rgb = vreinterpretq_u32_u8(vcombine_u8(vmovn_u16(first), vmovn_u16(second)));  // R | G << 8 | B << 16
        if constexpr (F == PixelFormat::Rgb565 || F == PixelFormat::Rgb565Be) {
            // putRgb's ((rgb << 8) & 0xF800) | ((rgb >> 5) & 0x07E0) | ((rgb >> 19) & 0x1F), four at once.
            uint32x4_t v = vandq_u32(vshlq_n_u32(rgb, 8), vdupq_n_u32(0xF800));
            v = vorrq_u32(v, vandq_u32(vshrq_n_u32(rgb, 5), vdupq_n_u32(0x07E0)));
            v = vorrq_u32(v, vandq_u32(vshrq_n_u32(rgb, 19), vdupq_n_u32(0x1F)));
            uint16x4_t p = vmovn_u32(v);
            if constexpr (F == PixelFormat::Rgb565Be)
                p = vreinterpret_u16_u8(vrev16_u8(vreinterpret_u8_u16(p)));
            if (count == 4) {  // byte stores (any alignment); little-endian u16s are the frame's bytes
                vst1_u8(out, vreinterpret_u8_u16(p));
                return;
            }
            std::uint8_t bytes[8];
            vst1_u8(bytes, vreinterpret_u8_u16(p));
            for (int k = 0; k < count; ++k)  // fixed-size copies: no library call
                std::memcpy(out + 2 * k, bytes + 2 * k, 2);
        } else {
            std::uint32_t pixels[4];
            vst1q_u32(pixels, rgb);
            for (int k = 0; k < count; ++k)
                putRgb<F>(out + k * bpp<F>(), pixels[k]);
        }
    }

    const std::uint8_t* origin_;
    std::size_t row_bytes_;
    int padded_width_;
    std::int32_t du_, dv_;
};

// Grey spans, eight pixels a step (GreySpansSse2's layout): each pixel's two neighbours of a
// reference row are one 16-bit lane load (left | right << 8), lerpGrey's four (p * w) >> 8
// terms are widening multiplies narrowed by 8, and the rounding is done in 16-bit lanes.
template <PixelFormat F>
class GreySpansNeon {
public:
    GreySpansNeon(const std::uint8_t* reference, int padded_width, std::int32_t du, std::int32_t dv)
        : origin_(reference + std::size_t(padded_width) + 1), padded_width_(padded_width), du_(du), dv_(dv)
    {
    }

    void run(std::int32_t u, std::int32_t v, int count, std::uint8_t* out) const
    {
        const std::uint8_t* const top_row = origin_;  // locals: frame stores may alias members
        const std::uint8_t* const bottom_row = origin_ + padded_width_;
        const int32x4_t index = {0, 1, 2, 3};
        uint32x4_t u0 = vreinterpretq_u32_s32(vmlaq_n_s32(vdupq_n_s32(u), index, du_));
        uint32x4_t v0 = vreinterpretq_u32_s32(vmlaq_n_s32(vdupq_n_s32(v), index, dv_));
        const uint32x4_t du4 = vdupq_n_u32(std::uint32_t(du_) * 4u), dv4 = vdupq_n_u32(std::uint32_t(dv_) * 4u);
        const uint32x4_t byte = vdupq_n_u32(0xFF);
        for (; count > 0; count -= 8, out += 8 * bpp<F>()) {
            const uint32x4_t u1 = vaddq_u32(u0, du4), v1 = vaddq_u32(v0, dv4);
            std::int32_t at[8];
            vst1q_s32(at, offsets(u0, v0));
            vst1q_s32(at + 4, offsets(u1, v1));
            for (int k = count; k < 8; ++k)  // lanes past the end: the first pixel's neighbours
                at[k] = at[0];
            uint16x8_t top = vdupq_n_u16(0), bottom = vdupq_n_u16(0);
            loadPairs(top_row, bottom_row, at, top, bottom, std::make_index_sequence<8>());
            // bilinearWeights of the eight pixels in 16-bit lanes (8-bit fractions).
            const uint16x8_t fx = vcombine_u16(vmovn_u32(vandq_u32(vshrq_n_u32(u0, 8), byte)),
                                               vmovn_u32(vandq_u32(vshrq_n_u32(u1, 8), byte)));
            const uint16x8_t fy = vcombine_u16(vmovn_u32(vandq_u32(vshrq_n_u32(v0, 8), byte)),
                                               vmovn_u32(vandq_u32(vshrq_n_u32(v1, 8), byte)));
            const uint16x8_t full = vdupq_n_u16(256);
            const uint16x8_t gx = vsubq_u16(full, fx), gy = vsubq_u16(full, fy);
            uint16x8_t w00 = vmulq_u16(gx, gy);                           // wraps 65536 to 0
            w00 = vsubq_u16(w00, vshrq_n_u16(vceqq_u16(w00, vdupq_n_u16(0)), 15));  // ... then 65535
            const uint16x8_t mask = vdupq_n_u16(0xFF);
            uint16x8_t sum = term(vandq_u16(top, mask), w00);
            sum = vaddq_u16(sum, term(vshrq_n_u16(top, 8), vmulq_u16(fx, gy)));
            sum = vaddq_u16(sum, term(vandq_u16(bottom, mask), vmulq_u16(gx, fy)));
            sum = vaddq_u16(sum, term(vshrq_n_u16(bottom, 8), vmulq_u16(fx, fy)));
            const uint16x8_t grey = vshrq_n_u16(vaddq_u16(sum, vdupq_n_u16(128)), 8);
            store(grey, count < 8 ? count : 8, out);
            u0 = vaddq_u32(u1, du4), v0 = vaddq_u32(v1, dv4);
        }
    }

private:
    // (v >> 16) * padded_width + (u >> 16), from the pixel at reference (0, 0).
    int32x4_t offsets(uint32x4_t u, uint32x4_t v) const
    {
        return vmlaq_n_s32(vshrq_n_s32(vreinterpretq_s32_u32(u), 16), vshrq_n_s32(vreinterpretq_s32_u32(v), 16), padded_width_);
    }
    template <int lane>
    static uint16x8_t load(uint16x8_t into, const std::uint8_t* row, const std::int32_t* at)
    {
        std::uint16_t pair;  // memcpy: the pair may sit at any byte
        std::memcpy(&pair, row + std::ptrdiff_t(at[lane]), 2);
        return vsetq_lane_u16(pair, into, lane);
    }
    // Lane k of top and bottom: pixel k's neighbour pairs (GreySpansSse2::loadPairs).
    template <std::size_t... k>
    static void loadPairs(const std::uint8_t* top_row, const std::uint8_t* bottom_row, const std::int32_t* at,
                          uint16x8_t& top, uint16x8_t& bottom, std::index_sequence<k...>)
    {
        ((top = load<int(k)>(top, top_row, at), bottom = load<int(k)>(bottom, bottom_row, at)), ...);
    }
    // (p * w) >> 8 in eight 16-bit lanes (p <= 255, w <= 65535: the product needs 24 bits).
    static uint16x8_t term(uint16x8_t p, uint16x8_t w)
    {
        return vcombine_u16(vshrn_n_u32(vmull_u16(vget_low_u16(p), vget_low_u16(w)), 8),
                            vshrn_n_u32(vmull_u16(vget_high_u16(p), vget_high_u16(w)), 8));
    }
    static void store(uint16x8_t grey, int count, std::uint8_t* out)
    {
        if constexpr (F == PixelFormat::Gray8 || F == PixelFormat::Rgb565 || F == PixelFormat::Rgb565Be) {
            std::uint8_t pixels[16];
            if constexpr (F == PixelFormat::Gray8) {
                vst1_u8(pixels, vmovn_u16(grey));
            } else {
                // putPixel's ((v >> 3) << 11) | ((v >> 2) << 5) | (v >> 3) for R = G = B = v.
                uint16x8_t p = vorrq_u16(vshlq_n_u16(vshrq_n_u16(grey, 3), 11), vshlq_n_u16(vshrq_n_u16(grey, 2), 5));
                p = vorrq_u16(p, vshrq_n_u16(grey, 3));
                if constexpr (F == PixelFormat::Rgb565Be)
                    p = vreinterpretq_u16_u8(vrev16q_u8(vreinterpretq_u8_u16(p)));
                vst1q_u8(pixels, vreinterpretq_u8_u16(p));
            }
            if (count == 8) {
                std::memcpy(out, pixels, 8 * bpp<F>());
                return;
            }
            for (int k = 0; k < count; ++k)  // fixed-size copies: no library call
                std::memcpy(out + k * bpp<F>(), pixels + k * bpp<F>(), bpp<F>());
        } else {
            std::uint16_t levels[8];
            vst1q_u16(levels, grey);
            for (int k = 0; k < count; ++k)
                putGrey<F>(out + k * bpp<F>(), levels[k]);
        }
    }

    const std::uint8_t* origin_;
    int padded_width_;
    std::int32_t du_, dv_;
};

#endif
