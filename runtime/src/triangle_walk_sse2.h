// SSE2 forms of the span samplers (every x86-64 CPU): colour four pixels a step, grey eight, the
// same integers as bilinearWeights, lerpRgb and lerpGrey. Included by triangle_walk.cpp inside
// its anonymous namespace, after the samplers and pixel helpers they use.
#pragma once

#if defined(__SSE2__)
// Colour spans in SSE2, four pixels a step, the same integers as lerpRgb (bilinearWeights and
// the (p * w) >> 8 terms): the weights of four pixels come from 16-bit lanes at once (8-bit
// fractions, products of at most 256 * 256 with w00 capped at 65535), two pixels share each
// multiply-high, and the result stays in 16-bit lanes (R, G, B, 0 per pixel) for packing.
struct Quad {
    __m128i first, second;  // pixels 0, 1 and 2, 3: R, G, B, 0 each in 16-bit lanes
};

// Bilinear weights of four pixels at 16.16 positions (u_k, v_k): top = w00 x4 | w01 x4 per
// 16-bit lane is built per pixel pair below; here the four of each kind in 16-bit lanes.
inline void quadWeights(__m128i u, __m128i v, __m128i& top, __m128i& bottom)
{
    const __m128i byte = _mm_set1_epi32(0xFF);
    const __m128i fx = _mm_and_si128(_mm_srli_epi32(u, 8), byte), fy = _mm_and_si128(_mm_srli_epi32(v, 8), byte);
    const __m128i f = _mm_packs_epi32(fx, fy);                 // fx0..3, fy0..3
    const __m128i g = _mm_sub_epi16(_mm_set1_epi16(256), f);   // gx0..3, gy0..3
    const __m128i x = _mm_unpacklo_epi64(g, f);                // gx0..3, fx0..3
    top = _mm_mullo_epi16(x, _mm_unpackhi_epi64(g, g));        // w00 (mod 2^16), w01
    bottom = _mm_mullo_epi16(x, _mm_unpackhi_epi64(f, f));     // w10, w11
    // w00 = 65536 (fx = fy = 0) wrapped to 0: make it 65535 as bilinearWeights does. No other
    // w00 is 0 (both factors are at least 1); w01 may be, so only the low half is corrected.
    const __m128i low = _mm_setr_epi32(-1, -1, 0, 0);
    top = _mm_add_epi16(top, _mm_and_si128(_mm_cmpeq_epi16(top, _mm_setzero_si128()), low));
}

// Pixels p and q (pointers to their top-left neighbours) with their weights, lanes 0-3 for p
// and 4-7 for q: returns R, G, B, 0 of both in 16-bit lanes.
inline __m128i lerpPair(const std::uint8_t* p, const std::uint8_t* q, std::size_t row_bytes, __m128i w00, __m128i w01,
                        __m128i w10, __m128i w11)
{
    const __m128i zero = _mm_setzero_si128();
    const __m128i top = _mm_unpacklo_epi32(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(p)),
                                           _mm_loadl_epi64(reinterpret_cast<const __m128i*>(q)));
    const __m128i bottom = _mm_unpacklo_epi32(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(p + row_bytes)),
                                              _mm_loadl_epi64(reinterpret_cast<const __m128i*>(q + row_bytes)));
    // Bytes into the high halves of 16-bit lanes (p << 8): the multiply-high gives (p * w) >> 8.
    __m128i sum = _mm_mulhi_epu16(_mm_unpacklo_epi8(zero, top), w00);
    sum = _mm_add_epi16(sum, _mm_mulhi_epu16(_mm_unpackhi_epi8(zero, top), w01));
    sum = _mm_add_epi16(sum, _mm_mulhi_epu16(_mm_unpacklo_epi8(zero, bottom), w10));
    sum = _mm_add_epi16(sum, _mm_mulhi_epu16(_mm_unpackhi_epi8(zero, bottom), w11));
    return _mm_srli_epi16(_mm_add_epi16(sum, _mm_set1_epi16(128)), 8);
}

// Four RGB565 values from R, G, B, 0 lanes: (R & 0xF8) << 8 | (G & 0xFC) << 3 | B >> 3.
inline __m128i pack565(const Quad& q)
{
    const __m128i mask = _mm_setr_epi16(0xF8, 0xFC, 0xF8, 0, 0xF8, 0xFC, 0xF8, 0);
    const __m128i mul = _mm_setr_epi16(256, 8, 1, 0, 256, 8, 1, 0);
    __m128i a = _mm_madd_epi16(_mm_and_si128(q.first, mask), mul);  // per pixel: R'<<8 + G'<<3, B'
    __m128i b = _mm_madd_epi16(_mm_and_si128(q.second, mask), mul);
    a = _mm_or_si128(a, _mm_srli_epi64(a, 35));  // low 32 bits of each pixel: the 565 value
    b = _mm_or_si128(b, _mm_srli_epi64(b, 35));
    __m128i v = _mm_castps_si128(_mm_shuffle_ps(_mm_castsi128_ps(a), _mm_castsi128_ps(b), _MM_SHUFFLE(2, 0, 2, 0)));
    v = _mm_srai_epi32(_mm_slli_epi32(v, 16), 16);  // sign-extend so the signed pack keeps every bit
    return _mm_packs_epi32(v, v);
}

template <PixelFormat F>
inline void storeQuad(const Quad& q, std::uint8_t* out)
{
    if constexpr (F == PixelFormat::Rgb565) {
        _mm_storel_epi64(reinterpret_cast<__m128i*>(out), pack565(q));
    } else if constexpr (F == PixelFormat::Rgb565Be) {
        const __m128i v = pack565(q);
        _mm_storel_epi64(reinterpret_cast<__m128i*>(out), _mm_or_si128(_mm_slli_epi16(v, 8), _mm_srli_epi16(v, 8)));
    } else if constexpr (F == PixelFormat::Xrgb8888) {
        const __m128i alpha = _mm_setr_epi16(0, 0, 0, 255, 0, 0, 0, 255);
        auto bgr = [&](__m128i v) {
            return _mm_or_si128(_mm_shufflehi_epi16(_mm_shufflelo_epi16(v, _MM_SHUFFLE(3, 0, 1, 2)), _MM_SHUFFLE(3, 0, 1, 2)),
                                alpha);
        };
        _mm_storeu_si128(reinterpret_cast<__m128i*>(out), _mm_packus_epi16(bgr(q.first), bgr(q.second)));
    } else {
        std::uint32_t rgb[4];
        _mm_storeu_si128(reinterpret_cast<__m128i*>(rgb), _mm_packus_epi16(q.first, q.second));
        for (int k = 0; k < 4; ++k)
            putRgb<F>(out + k * bpp<F>(), rgb[k]);
    }
}

// Stores the first `count` (1..3) pixels of a step: the lanes past a span's end must not touch
// the frame (another triangle, or the background, owns those pixels).
template <PixelFormat F>
inline void storePartialQuad(const Quad& q, int count, std::uint8_t* out)
{
    if constexpr (F == PixelFormat::Rgb565 || F == PixelFormat::Rgb565Be) {
        std::uint8_t pixels[8];
        storeQuad<F>(q, pixels);
        if (count >= 2)
            std::memcpy(out, pixels, 4);
        if (count != 2)  // the first pixel (count 1) or the third (count 3)
            std::memcpy(out + 2 * (count - 1), pixels + 2 * (count - 1), 2);
    } else {
        std::uint8_t pixels[4 * 4];
        storeQuad<F>(q, pixels);
        for (int k = 0; k < count; ++k)  // fixed-size copies: no library call
            std::memcpy(out + k * bpp<F>(), pixels + k * bpp<F>(), bpp<F>());
    }
}

// The colour spans of one triangle, four pixels a step. What is fixed for the triangle (the
// steps of four lanes, the reference image's origin) is set up once, so a span costs little more
// than its steps (spans average about ten pixels). In a span's last step the lanes past the end
// repeat the first pixel's neighbours (always inside the image) and only the span's pixels are
// stored.
template <PixelFormat F>
class ColourSpansSse2 {
public:
    ColourSpansSse2(const std::uint8_t* reference, int padded_width, std::int32_t du, std::int32_t dv)
        // Offsets are taken from the pixel at reference (0, 0), inside the one-pixel border, so
        // the border's +1 in both coordinates is already in the base.
        : origin_(reference + (std::size_t(padded_width) + 1) * 4), row_bytes_(std::size_t(padded_width) * 4),
          du_lanes_(lanes(0, du)), dv_lanes_(lanes(0, dv)), du4_(_mm_set1_epi32(int(std::uint32_t(du) * 4u))),
          dv4_(_mm_set1_epi32(int(std::uint32_t(dv) * 4u))), row_col_(_mm_set1_epi32(padded_width | (1 << 16)))
    {
    }

    // `count` pixels from 16.16 position (u, v), stepping (du, dv) a pixel; the caller checked that
    // every position of the span lies in [-1, W) x [-1, H).
    void run(std::int32_t u, std::int32_t v, int count, std::uint8_t* out) const
    {
        // Lane k holds u + k * du; unsigned arithmetic because lanes past the span's end may wrap.
        __m128i uq = _mm_add_epi32(_mm_set1_epi32(u), du_lanes_), vq = _mm_add_epi32(_mm_set1_epi32(v), dv_lanes_);
        for (; count > 0; count -= 4, out += 4 * bpp<F>()) {
            // Offset (v >> 16) * padded_width + (u >> 16) by one multiply-add of 16-bit halves:
            // both coordinates are in -1..4095 and padded_width <= 4098 for the span's pixels.
            __m128i offset = _mm_madd_epi16(_mm_or_si128(_mm_and_si128(_mm_srai_epi32(vq, 16), _mm_set1_epi32(0xFFFF)),
                                                         _mm_slli_epi32(_mm_srai_epi32(uq, 16), 16)),
                                            row_col_);
            if (count < 4) {  // lanes past the end: the first pixel's offset
                const __m128i keep = _mm_cmplt_epi32(_mm_setr_epi32(0, 1, 2, 3), _mm_set1_epi32(count));
                offset = _mm_or_si128(_mm_and_si128(keep, offset), _mm_andnot_si128(keep, _mm_shuffle_epi32(offset, 0)));
            }
            alignas(16) std::int32_t at[4];
            _mm_store_si128(reinterpret_cast<__m128i*>(at), offset);
            __m128i top, bottom;
            quadWeights(uq, vq, top, bottom);
            uq = _mm_add_epi32(uq, du4_);
            vq = _mm_add_epi32(vq, dv4_);
            const __m128i t0 = _mm_unpacklo_epi16(top, top), t1 = _mm_unpackhi_epi16(top, top);
            const __m128i b0 = _mm_unpacklo_epi16(bottom, bottom), b1 = _mm_unpackhi_epi16(bottom, bottom);
            Quad q;
            q.first = lerpPair(origin_ + std::ptrdiff_t(at[0]) * 4, origin_ + std::ptrdiff_t(at[1]) * 4, row_bytes_,
                               _mm_unpacklo_epi32(t0, t0), _mm_unpacklo_epi32(t1, t1), _mm_unpacklo_epi32(b0, b0),
                               _mm_unpacklo_epi32(b1, b1));
            q.second = lerpPair(origin_ + std::ptrdiff_t(at[2]) * 4, origin_ + std::ptrdiff_t(at[3]) * 4, row_bytes_,
                                _mm_unpackhi_epi32(t0, t0), _mm_unpackhi_epi32(t1, t1), _mm_unpackhi_epi32(b0, b0),
                                _mm_unpackhi_epi32(b1, b1));
            if (count >= 4)
                storeQuad<F>(q, out);
            else
                storePartialQuad<F>(q, count, out);
        }
    }

private:
    static __m128i lanes(std::int32_t a, std::int32_t d)
    {
        const std::uint32_t ua = std::uint32_t(a), ud = std::uint32_t(d);
        return _mm_setr_epi32(int(ua), int(ua + ud), int(ua + 2 * ud), int(ua + 3 * ud));
    }
    const std::uint8_t* origin_;
    std::size_t row_bytes_;
    __m128i du_lanes_, dv_lanes_, du4_, dv4_, row_col_;
};

// Grey spans in SSE2, eight pixels a step in 16-bit lanes: each pixel's two neighbours of a
// reference row are one 16-bit load (left | right << 8), so a step is 16 loads straight into
// lanes; then lerpGrey's four terms (p * w) >> 8 as multiply-highs of p << 8 (the colour path's
// trick) and the rounding, all eight at once. Lanes past a span's end read the first pixel's
// neighbours; only the span's pixels are stored.
template <PixelFormat F>
class GreySpansSse2 {
public:
    GreySpansSse2(const std::uint8_t* reference, int padded_width, std::int32_t du, std::int32_t dv)
        : origin_(reference + std::size_t(padded_width) + 1), padded_width_(padded_width), du_(du), dv_(dv)
    {
    }

    void run(std::int32_t u, std::int32_t v, int count, std::uint8_t* out) const
    {
        const std::uint8_t* const top_row = origin_;  // locals: frame stores may alias members
        const std::uint8_t* const bottom_row = origin_ + padded_width_;
        const std::uint32_t du = std::uint32_t(du_), dv = std::uint32_t(dv_);
        // Lanes 0-3 and 4-7 of the positions, wrapping as unsigned past the span's end.
        __m128i u0 = _mm_setr_epi32(int(std::uint32_t(u)), int(std::uint32_t(u) + du), int(std::uint32_t(u) + 2 * du),
                                    int(std::uint32_t(u) + 3 * du));
        __m128i v0 = _mm_setr_epi32(int(std::uint32_t(v)), int(std::uint32_t(v) + dv), int(std::uint32_t(v) + 2 * dv),
                                    int(std::uint32_t(v) + 3 * dv));
        const __m128i du4 = _mm_set1_epi32(int(4 * du)), dv4 = _mm_set1_epi32(int(4 * dv));
        const __m128i du8 = _mm_set1_epi32(int(8 * du)), dv8 = _mm_set1_epi32(int(8 * dv));
        const __m128i row_col = _mm_set1_epi32(padded_width_ | (1 << 16)), low16 = _mm_set1_epi32(0xFFFF);
        for (; count > 0; count -= 8, out += 8 * bpp<F>()) {
            const __m128i u1 = _mm_add_epi32(u0, du4), v1 = _mm_add_epi32(v0, dv4);
            alignas(16) std::int32_t at[8];
            _mm_store_si128(reinterpret_cast<__m128i*>(at), offsets(u0, v0, row_col, low16));
            _mm_store_si128(reinterpret_cast<__m128i*>(at + 4), offsets(u1, v1, row_col, low16));
            for (int k = count; k < 8; ++k)  // lanes past the end: the first pixel's neighbours
                at[k] = at[0];
            __m128i top = _mm_setzero_si128(), bottom = _mm_setzero_si128();
            loadPairs(top_row, bottom_row, at, top, bottom, std::make_index_sequence<8>());
            // bilinearWeights of the eight pixels in 16-bit lanes (8-bit fractions).
            const __m128i byte = _mm_set1_epi32(0xFF);
            const __m128i fx = _mm_packs_epi32(_mm_and_si128(_mm_srli_epi32(u0, 8), byte), _mm_and_si128(_mm_srli_epi32(u1, 8), byte));
            const __m128i fy = _mm_packs_epi32(_mm_and_si128(_mm_srli_epi32(v0, 8), byte), _mm_and_si128(_mm_srli_epi32(v1, 8), byte));
            const __m128i full = _mm_set1_epi16(256);
            const __m128i gx = _mm_sub_epi16(full, fx), gy = _mm_sub_epi16(full, fy);
            __m128i w00 = _mm_mullo_epi16(gx, gy);
            w00 = _mm_add_epi16(w00, _mm_cmpeq_epi16(w00, _mm_setzero_si128()));  // 65536 wrapped to 0 -> 65535
            const __m128i high = _mm_set1_epi16(std::int16_t(0xFF00));
            // p << 8 in each lane: the left neighbour is the low byte, the right one the high byte.
            __m128i sum = _mm_mulhi_epu16(_mm_slli_epi16(top, 8), w00);
            sum = _mm_add_epi16(sum, _mm_mulhi_epu16(_mm_and_si128(top, high), _mm_mullo_epi16(fx, gy)));
            sum = _mm_add_epi16(sum, _mm_mulhi_epu16(_mm_slli_epi16(bottom, 8), _mm_mullo_epi16(gx, fy)));
            sum = _mm_add_epi16(sum, _mm_mulhi_epu16(_mm_and_si128(bottom, high), _mm_mullo_epi16(fx, fy)));
            const __m128i grey = _mm_srli_epi16(_mm_add_epi16(sum, _mm_set1_epi16(128)), 8);
            store(grey, count < 8 ? count : 8, out);
            u0 = _mm_add_epi32(u0, du8), v0 = _mm_add_epi32(v0, dv8);
        }
    }

private:
    // (v >> 16) * padded_width + (u >> 16) by one multiply-add of 16-bit halves (ColourSpansSse2).
    static __m128i offsets(__m128i u, __m128i v, __m128i row_col, __m128i low16)
    {
        return _mm_madd_epi16(_mm_or_si128(_mm_and_si128(_mm_srai_epi32(v, 16), low16), _mm_slli_epi32(_mm_srai_epi32(u, 16), 16)),
                              row_col);
    }
    template <int lane>
    static __m128i load(__m128i into, const std::uint8_t* row, const std::int32_t* at)
    {
        std::uint16_t pair;
        std::memcpy(&pair, row + std::ptrdiff_t(at[lane]), 2);
        return _mm_insert_epi16(into, pair, lane);
    }
    // Lane k of top and bottom: the neighbour pairs of pixel k in the two reference rows (the
    // lane of an insert must be a constant, hence the index sequence).
    template <std::size_t... k>
    static void loadPairs(const std::uint8_t* top_row, const std::uint8_t* bottom_row, const std::int32_t* at,
                          __m128i& top, __m128i& bottom, std::index_sequence<k...>)
    {
        ((top = load<int(k)>(top, top_row, at), bottom = load<int(k)>(bottom, bottom_row, at)), ...);
    }
    // Eight grey levels (16-bit lanes, 0..255) -> the first `count` pixels in the frame's format.
    static void store(__m128i grey, int count, std::uint8_t* out)
    {
        alignas(16) std::uint8_t pixels[32];
        if constexpr (F == PixelFormat::Gray8) {
            _mm_storel_epi64(reinterpret_cast<__m128i*>(pixels), _mm_packus_epi16(grey, grey));
        } else if constexpr (F == PixelFormat::Rgb565 || F == PixelFormat::Rgb565Be) {
            // putPixel's ((v >> 3) << 11) | ((v >> 2) << 5) | (v >> 3) for R = G = B = v.
            const __m128i r = _mm_slli_epi16(_mm_and_si128(grey, _mm_set1_epi16(0xF8)), 8);
            const __m128i g = _mm_slli_epi16(_mm_and_si128(grey, _mm_set1_epi16(0xFC)), 3);
            __m128i v = _mm_or_si128(_mm_or_si128(r, g), _mm_srli_epi16(grey, 3));
            if constexpr (F == PixelFormat::Rgb565Be)
                v = _mm_or_si128(_mm_slli_epi16(v, 8), _mm_srli_epi16(v, 8));
            _mm_store_si128(reinterpret_cast<__m128i*>(pixels), v);
        } else if constexpr (F == PixelFormat::Xrgb8888) {
            const __m128i bytes = _mm_packus_epi16(grey, grey);                                   // v0..v7
            const __m128i vv = _mm_unpacklo_epi8(bytes, bytes);                                   // v v
            const __m128i va = _mm_unpacklo_epi8(bytes, _mm_set1_epi8(static_cast<char>(0xFF)));  // v 0xFF
            _mm_store_si128(reinterpret_cast<__m128i*>(pixels), _mm_unpacklo_epi16(vv, va));       // v v v FF
            _mm_store_si128(reinterpret_cast<__m128i*>(pixels + 16), _mm_unpackhi_epi16(vv, va));
        } else {
            alignas(16) std::uint16_t levels[8];
            _mm_store_si128(reinterpret_cast<__m128i*>(levels), grey);
            for (int k = 0; k < count; ++k)
                putGrey<F>(out + k * bpp<F>(), levels[k]);
            return;
        }
        if (count == 8) {
            std::memcpy(out, pixels, 8 * bpp<F>());
            return;
        }
        for (int k = 0; k < count; ++k)  // fixed-size copies: no library call
            std::memcpy(out + k * bpp<F>(), pixels + k * bpp<F>(), bpp<F>());
    }

    const std::uint8_t* origin_;
    int padded_width_;
    std::int32_t du_, dv_;
};
#endif
