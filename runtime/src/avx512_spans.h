// AVX-512 (F, BW, VL) form of the colour span sampler: sixteen pixels a step, with the lanes
// past a span's end masked off (no partial-store branches). Exactly ColourSpansAvx2's integers
// (bilinearWeights and the (p * w) >> 8 terms), so frames are bit-identical. Included by
// renderer.cpp inside its anonymous namespace after avx2_spans.h and avx512_texture.h.
#pragma once

#if AAMRT_HAVE_AVX2

// Eight pixels' bilinear weights in the lane layout of one lerp: 128-bit lane L holds pixels
// 2L and 2L + 1, four 16-bit lanes each (their R, G, B, X). `fx`, `fy`: the 8-bit fractions of
// sixteen pixels in the low words of 32-bit lanes; `pick` selects eight of them (word 2k for
// pixel k), each four times.
struct OctWeights {
    __m512i w00, w01, w10, w11;
};

AAMRT_AVX512 inline OctWeights octWeights(__m512i fx, __m512i fy, __m512i pick)
{
    const __m512i x = _mm512_permutexvar_epi16(pick, fx), y = _mm512_permutexvar_epi16(pick, fy);
    const __m512i full = _mm512_set1_epi16(256);
    const __m512i gx = _mm512_sub_epi16(full, x), gy = _mm512_sub_epi16(full, y);
    OctWeights w;
    w.w00 = _mm512_mullo_epi16(gx, gy);
    // 256 * 256 wraps to 0; bilinearWeights caps it at 65535 (no other w00 is 0).
    w.w00 = _mm512_mask_mov_epi16(w.w00, _mm512_cmpeq_epi16_mask(w.w00, _mm512_setzero_si512()), _mm512_set1_epi16(-1));
    w.w01 = _mm512_mullo_epi16(x, gy);
    w.w10 = _mm512_mullo_epi16(gx, y);
    w.w11 = _mm512_mullo_epi16(x, y);
    return w;
}

// One reference row's neighbour pairs of eight pixels (offsets `at`), gathered 8 bytes each
// and interleaved per 128-bit lane as rowPairs does: left of 2L, left of 2L+1, right, right.
AAMRT_AVX512 inline __m512i gatherPairs16(const std::uint8_t* row, __m256i at)
{
    const __m512i interleave = _mm512_broadcast_i32x4(_mm_setr_epi8(0, 1, 2, 3, 8, 9, 10, 11, 4, 5, 6, 7, 12, 13, 14, 15));
    return _mm512_shuffle_epi8(_mm512_i32gather_epi64(at, reinterpret_cast<const long long*>(row), 4), interleave);
}

// Eight pixels: R, G, B, 0 in 16-bit lanes, pixels 2L, 2L + 1 in 128-bit lane L.
AAMRT_AVX512 inline __m512i lerpOct(const std::uint8_t* top_row, const std::uint8_t* bottom_row, __m256i at,
                                    const OctWeights& w)
{
    const __m512i zero = _mm512_setzero_si512();
    const __m512i top = gatherPairs16(top_row, at), bottom = gatherPairs16(bottom_row, at);
    __m512i sum = _mm512_mulhi_epu16(_mm512_unpacklo_epi8(zero, top), w.w00);
    sum = _mm512_add_epi16(sum, _mm512_mulhi_epu16(_mm512_unpackhi_epi8(zero, top), w.w01));
    sum = _mm512_add_epi16(sum, _mm512_mulhi_epu16(_mm512_unpacklo_epi8(zero, bottom), w.w10));
    sum = _mm512_add_epi16(sum, _mm512_mulhi_epu16(_mm512_unpackhi_epi8(zero, bottom), w.w11));
    return _mm512_srli_epi16(_mm512_add_epi16(sum, _mm512_set1_epi16(128)), 8);
}

// Eight pixels (R, G, B, 0 lanes, in order) -> eight RGB565 values, pack565's arithmetic.
AAMRT_AVX512 inline __m128i pack565Oct(__m512i p)
{
    const __m512i mask = _mm512_set1_epi64(0x000000F800FC00F8LL);
    const __m512i mul = _mm512_set1_epi64(0x0000000100080100LL);
    __m512i a = _mm512_madd_epi16(_mm512_and_si512(p, mask), mul);  // per pixel: R'<<8 + G'<<3, B'
    a = _mm512_or_si512(a, _mm512_srli_epi64(a, 35));
    return _mm512_cvtepi64_epi16(a);  // the low 16 bits of each pixel's 64-bit lane
}

// A triangle's colour spans, sixteen pixels a step (fixedRows' sampler interface).
template <PixelFormat F>
class ColourSpansAvx512 {
public:
    AAMRT_AVX512 ColourSpansAvx512(const std::uint8_t* reference, int padded_width, std::int32_t du, std::int32_t dv)
        : origin_(reference + (std::size_t(padded_width) + 1) * 4), row_bytes_(std::size_t(padded_width) * 4),
          padded_width_(padded_width), du_(du), dv_(dv)
    {
        // Lane k: k * du, wrapping (lanes past a span's end are never used for loads).
        const __m512i index = _mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);
        du_lanes_ = _mm512_mullo_epi32(_mm512_set1_epi32(du), index);
        dv_lanes_ = _mm512_mullo_epi32(_mm512_set1_epi32(dv), index);
    }

    AAMRT_AVX512 inline void run(std::int32_t u, std::int32_t v, int count, std::uint8_t* out) const
    {
        const std::uint8_t* const top_row = origin_;
        const std::uint8_t* const bottom_row = origin_ + row_bytes_;
        __m512i uq = _mm512_add_epi32(_mm512_set1_epi32(u), du_lanes_);
        __m512i vq = _mm512_add_epi32(_mm512_set1_epi32(v), dv_lanes_);
        const __m512i du16 = _mm512_set1_epi32(int(std::uint32_t(du_) * 16u)), dv16 = _mm512_set1_epi32(int(std::uint32_t(dv_) * 16u));
        const __m512i row_col = _mm512_set1_epi32(padded_width_ | (1 << 16)), low16 = _mm512_set1_epi32(0xFFFF);
        const __m512i byte = _mm512_set1_epi32(0xFF);
        // Word 2k of a 32-bit-lane vector is pixel k's low word: pixels 0-7 for the first lerp,
        // 8-15 for the second, each four times (128-bit lane L: pixels 2L, 2L + 1).
        const __m512i pick_first = _mm512_set_epi16(14, 14, 14, 14, 12, 12, 12, 12, 10, 10, 10, 10, 8, 8, 8, 8, 6, 6, 6, 6,
                                                    4, 4, 4, 4, 2, 2, 2, 2, 0, 0, 0, 0);
        const __m512i pick_second = _mm512_add_epi16(pick_first, _mm512_set1_epi16(16));
        for (; count > 0; count -= 16, out += 16 * bpp<F>()) {
            const __mmask16 live = count >= 16 ? __mmask16(0xFFFF) : __mmask16((1u << count) - 1u);
            // Offsets as the AVX2 sampler; lanes past the end read pixel (0, 0), inside the image.
            const __m512i offset = _mm512_maskz_mov_epi32(
                live, _mm512_madd_epi16(_mm512_or_si512(_mm512_and_si512(_mm512_srai_epi32(vq, 16), low16),
                                                        _mm512_slli_epi32(_mm512_srai_epi32(uq, 16), 16)),
                                        row_col));
            const __m512i fx = _mm512_and_si512(_mm512_srli_epi32(uq, 8), byte);
            const __m512i fy = _mm512_and_si512(_mm512_srli_epi32(vq, 8), byte);
            const __m512i first = lerpOct(top_row, bottom_row, _mm512_castsi512_si256(offset), octWeights(fx, fy, pick_first));
            const __m512i second =
                lerpOct(top_row, bottom_row, _mm512_extracti64x4_epi64(offset, 1), octWeights(fx, fy, pick_second));
            uq = _mm512_add_epi32(uq, du16);
            vq = _mm512_add_epi32(vq, dv16);
            __m256i pixels = _mm256_inserti128_si256(_mm256_castsi128_si256(pack565Oct(first)), pack565Oct(second), 1);
            if constexpr (F == PixelFormat::Rgb565Be)
                pixels = _mm256_or_si256(_mm256_slli_epi16(pixels, 8), _mm256_srli_epi16(pixels, 8));
            _mm256_mask_storeu_epi16(out, live, pixels);
        }
    }

private:
    const std::uint8_t* origin_;
    std::size_t row_bytes_;
    int padded_width_;
    std::int32_t du_, dv_;
    __m512i du_lanes_, dv_lanes_;
};

template <PixelFormat F>
AAMRT_AVX512 void fixedRowsColourAvx512(const TriangleRaster::RowWalker& walker, TriangleRows rows, const FixedMap& fm,
                                        const std::uint8_t* reference, int padded_width, const Frame& frame,
                                        std::uint32_t& covered)
{
    fixedRows<F>(walker, rows, fm, ColourSpansAvx512<F>(reference, padded_width, fm.du, fm.dv), frame, covered);
}

#endif
