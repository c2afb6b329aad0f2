// AVX2 form of the colour span sampler (eight pixels a step instead of SSE2's four), for x86-64
// CPUs that have it: exactly ColourSpansSse2's integers, so frames are bit-identical. Included by
// triangle_walk.cpp inside its anonymous namespace, after the pixel helpers (bpp, putRgb of
// pixel_formats.h) and the fixed map (FixedMap, fixedRows) it uses; AAMRT_AVX2 is in simd.h.
#pragma once

#if AAMRT_HAVE_AVX2

// ---- colour spans: eight pixels a step --------------------------------------------------------

// Bilinear weights (bilinearWeights' integers) of four pixels in the lane layout of one lerp:
// `pick` moves byte 1 (the 8-bit fraction of a 16.16 position) of two pixels' 32-bit lanes into
// the 16-bit lanes 0-3 and 4-7 of each half, so each pixel's weight covers its R, G, B, X lanes.
struct PairWeights {
    __m256i w00, w01, w10, w11;
};

AAMRT_AVX2 inline PairWeights pairWeights(__m256i u, __m256i v, __m256i pick)
{
    const __m256i fx = _mm256_shuffle_epi8(u, pick), fy = _mm256_shuffle_epi8(v, pick);
    const __m256i full = _mm256_set1_epi16(256);
    const __m256i gx = _mm256_sub_epi16(full, fx), gy = _mm256_sub_epi16(full, fy);
    PairWeights w;
    w.w00 = _mm256_mullo_epi16(gx, gy);
    // 256 * 256 wraps to 0; bilinearWeights caps it at 65535 (no other w00 is 0: gx, gy >= 1).
    w.w00 = _mm256_add_epi16(w.w00, _mm256_cmpeq_epi16(w.w00, _mm256_setzero_si256()));
    w.w01 = _mm256_mullo_epi16(fx, gy);
    w.w10 = _mm256_mullo_epi16(gx, fy);
    w.w11 = _mm256_mullo_epi16(fx, fy);
    return w;
}

// One reference row's neighbour pairs (8 bytes: left and right pixel) of four pixels a, b | c, d,
// as lerpPair's unpacklo_epi32(p, q) in each half.
AAMRT_AVX2 inline __m256i rowPairs(const std::uint8_t* base, std::int32_t a, std::int32_t b, std::int32_t c, std::int32_t d)
{
    auto at = [base](std::int32_t offset) {
        return _mm_loadl_epi64(reinterpret_cast<const __m128i*>(base + std::ptrdiff_t(offset) * 4));
    };
    return _mm256_inserti128_si256(_mm256_castsi128_si256(_mm_unpacklo_epi32(at(a), at(b))), _mm_unpacklo_epi32(at(c), at(d)),
                                   1);
}

// lerpPair for pixels (a, b) in the low half and (c, d) in the high half: R, G, B, 0 of each in
// 16-bit lanes.
AAMRT_AVX2 inline __m256i lerpPairs(const std::uint8_t* top_row, const std::uint8_t* bottom_row, std::int32_t a, std::int32_t b,
                                    std::int32_t c, std::int32_t d, const PairWeights& w)
{
    const __m256i zero = _mm256_setzero_si256();
    const __m256i top = rowPairs(top_row, a, b, c, d), bottom = rowPairs(bottom_row, a, b, c, d);
    __m256i sum = _mm256_mulhi_epu16(_mm256_unpacklo_epi8(zero, top), w.w00);
    sum = _mm256_add_epi16(sum, _mm256_mulhi_epu16(_mm256_unpackhi_epi8(zero, top), w.w01));
    sum = _mm256_add_epi16(sum, _mm256_mulhi_epu16(_mm256_unpacklo_epi8(zero, bottom), w.w10));
    sum = _mm256_add_epi16(sum, _mm256_mulhi_epu16(_mm256_unpackhi_epi8(zero, bottom), w.w11));
    return _mm256_srli_epi16(_mm256_add_epi16(sum, _mm256_set1_epi16(128)), 8);
}

// Eight pixels as R, G, B, 0 16-bit lanes: first = pixels 0, 1 | 4, 5, second = 2, 3 | 6, 7.
struct Oct {
    __m256i first, second;
};

// pack565 per half: the low 8 bytes of each half are four RGB565 values (0-3 | 4-7).
AAMRT_AVX2 inline __m256i pack565Avx2(const Oct& o)
{
    const __m256i mask = _mm256_setr_epi16(0xF8, 0xFC, 0xF8, 0, 0xF8, 0xFC, 0xF8, 0, 0xF8, 0xFC, 0xF8, 0, 0xF8, 0xFC, 0xF8, 0);
    const __m256i mul = _mm256_setr_epi16(256, 8, 1, 0, 256, 8, 1, 0, 256, 8, 1, 0, 256, 8, 1, 0);
    __m256i a = _mm256_madd_epi16(_mm256_and_si256(o.first, mask), mul);
    __m256i b = _mm256_madd_epi16(_mm256_and_si256(o.second, mask), mul);
    a = _mm256_or_si256(a, _mm256_srli_epi64(a, 35));
    b = _mm256_or_si256(b, _mm256_srli_epi64(b, 35));
    __m256i v = _mm256_castps_si256(_mm256_shuffle_ps(_mm256_castsi256_ps(a), _mm256_castsi256_ps(b), _MM_SHUFFLE(2, 0, 2, 0)));
    v = _mm256_srai_epi32(_mm256_slli_epi32(v, 16), 16);
    return _mm256_packs_epi32(v, v);
}

// R, G, B, 0 lanes -> B, G, R, 255 (XRGB8888's byte order).
AAMRT_AVX2 inline __m256i bgrx(__m256i v)
{
    const __m256i alpha = _mm256_setr_epi16(0, 0, 0, 255, 0, 0, 0, 255, 0, 0, 0, 255, 0, 0, 0, 255);
    return _mm256_or_si256(_mm256_shufflehi_epi16(_mm256_shufflelo_epi16(v, _MM_SHUFFLE(3, 0, 1, 2)), _MM_SHUFFLE(3, 0, 1, 2)),
                           alpha);
}

// Writes the first `count` (1..8) of the eight pixels in the frame's format: the pixels past a
// span's end belong to another triangle or the background.
template <PixelFormat F>
AAMRT_AVX2 inline void storeOct(const Oct& o, int count, std::uint8_t* out)
{
    if constexpr (F == PixelFormat::Rgb565 || F == PixelFormat::Rgb565Be || F == PixelFormat::Xrgb8888) {
        __m256i v;
        if constexpr (F == PixelFormat::Xrgb8888) {
            v = _mm256_packus_epi16(bgrx(o.first), bgrx(o.second));  // pixels 0-3 | 4-7, in order
        } else {
            v = pack565Avx2(o);
            if constexpr (F == PixelFormat::Rgb565Be)
                v = _mm256_or_si256(_mm256_slli_epi16(v, 8), _mm256_srli_epi16(v, 8));
            v = _mm256_permute4x64_epi64(v, 0x08);  // the low 8 bytes of each half, side by side
        }
        constexpr int b = bpp<F>();
        if (count == 8) {
            if constexpr (b == 2)
                _mm_storeu_si128(reinterpret_cast<__m128i*>(out), _mm256_castsi256_si128(v));
            else
                _mm256_storeu_si256(reinterpret_cast<__m256i*>(out), v);
            return;
        }
        alignas(32) std::uint8_t pixels[32];
        _mm256_store_si256(reinterpret_cast<__m256i*>(pixels), v);
        int at = 0;  // 4, 2 and 1 pixels: fixed-size copies, no library call
        if (count & 4)
            std::memcpy(out, pixels, 4 * b), at += 4;
        if (count & 2)
            std::memcpy(out + at * b, pixels + at * b, 2 * b), at += 2;
        if (count & 1)
            std::memcpy(out + at * b, pixels + at * b, b);
    } else {
        alignas(32) std::uint32_t rgb[8];
        _mm256_store_si256(reinterpret_cast<__m256i*>(rgb), _mm256_packus_epi16(o.first, o.second));
        for (int k = 0; k < count; ++k)
            putRgb<F>(out + k * bpp<F>(), rgb[k]);
    }
}

// The colour spans of one triangle, eight pixels a step: ColourSpansSse2's arithmetic, twice as
// wide, with the weights built straight in each lerp's lane layout (one byte shuffle per pixel
// quadruple instead of SSE2's unpack cascade).
template <PixelFormat F>
class ColourSpansAvx2 {
public:
    ColourSpansAvx2(const std::uint8_t* reference, int padded_width, std::int32_t du, std::int32_t dv)
        : origin_(reference + (std::size_t(padded_width) + 1) * 4), row_bytes_(std::size_t(padded_width) * 4),
          padded_width_(padded_width), du_(du), dv_(dv)
    {
    }

    AAMRT_AVX2 inline void run(std::int32_t u, std::int32_t v, int count, std::uint8_t* out) const
    {
        // Locals, so the stores to the frame (uint8_t, which may alias anything) do not force
        // reloads of the members.
        const std::uint8_t* const top_row = origin_;
        const std::uint8_t* const bottom_row = origin_ + row_bytes_;
        const __m256i index = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
        // Lane k: u + k * du, wrapping (lanes past the span's end are never used for loads).
        __m256i uq = _mm256_add_epi32(_mm256_set1_epi32(u), _mm256_mullo_epi32(_mm256_set1_epi32(du_), index));
        __m256i vq = _mm256_add_epi32(_mm256_set1_epi32(v), _mm256_mullo_epi32(_mm256_set1_epi32(dv_), index));
        const __m256i du8 = _mm256_set1_epi32(int(std::uint32_t(du_) * 8u)), dv8 = _mm256_set1_epi32(int(std::uint32_t(dv_) * 8u));
        const __m256i row_col = _mm256_set1_epi32(padded_width_ | (1 << 16)), low16 = _mm256_set1_epi32(0xFFFF);
        // Fraction bytes: pixels 0, 1 (bytes 1, 5) for lanes 0-3, 4-7 of the first lerp, pixels
        // 2, 3 (bytes 9, 13) for the second; the same within the high half (pixels 4-7).
        const __m256i pick_first = _mm256_setr_epi8(1, -1, 1, -1, 1, -1, 1, -1, 5, -1, 5, -1, 5, -1, 5, -1, 1, -1, 1, -1, 1,
                                                    -1, 1, -1, 5, -1, 5, -1, 5, -1, 5, -1);
        const __m256i pick_second = _mm256_setr_epi8(9, -1, 9, -1, 9, -1, 9, -1, 13, -1, 13, -1, 13, -1, 13, -1, 9, -1, 9, -1,
                                                     9, -1, 9, -1, 13, -1, 13, -1, 13, -1, 13, -1);
        for (; count > 0; count -= 8, out += 8 * bpp<F>()) {
            // Offset (v >> 16) * padded_width + (u >> 16) by one multiply-add of 16-bit halves.
            __m256i offset = _mm256_madd_epi16(
                _mm256_or_si256(_mm256_and_si256(_mm256_srai_epi32(vq, 16), low16), _mm256_slli_epi32(_mm256_srai_epi32(uq, 16), 16)),
                row_col);
            if (count < 8) {  // lanes past the end: the first pixel's offset
                const __m256i keep = _mm256_cmpgt_epi32(_mm256_set1_epi32(count), index);
                offset = _mm256_blendv_epi8(_mm256_permutevar8x32_epi32(offset, _mm256_setzero_si256()), offset, keep);
            }
            alignas(32) std::int32_t at[8];
            _mm256_store_si256(reinterpret_cast<__m256i*>(at), offset);
            Oct o;
            o.first = lerpPairs(top_row, bottom_row, at[0], at[1], at[4], at[5], pairWeights(uq, vq, pick_first));
            o.second = lerpPairs(top_row, bottom_row, at[2], at[3], at[6], at[7], pairWeights(uq, vq, pick_second));
            uq = _mm256_add_epi32(uq, du8);
            vq = _mm256_add_epi32(vq, dv8);
            storeOct<F>(o, count < 8 ? count : 8, out);
        }
    }

private:
    const std::uint8_t* origin_;
    std::size_t row_bytes_;
    int padded_width_;
    std::int32_t du_, dv_;
};

// A whole triangle of fixed-point spans in one AVX2 function (renderer.cpp's fixedRows compiled
// for AVX2), so the sampler is inlined into the row loop and its constants are set up once a
// triangle, not once a span: spans average about ten pixels.
template <PixelFormat F>
AAMRT_AVX2 void fixedRowsColourAvx2(const TriangleRaster::RowWalker& walker, TriangleRows rows, const FixedMap& fm,
                                    const std::uint8_t* reference, int padded_width, const Frame& frame,
                                    std::uint32_t& covered)
{
    fixedRows<F>(walker, rows, fm, ColourSpansAvx2<F>(reference, padded_width, fm.du, fm.dv), frame, covered);
}

#endif
