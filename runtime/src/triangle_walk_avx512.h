// AVX-512 (F, BW, VL) form of the colour span sampler for RGB565 frames (either byte order):
// sixteen lanes a step, eight for each of two rows' spans, lanes past a span's end masked off
// (no partial-store branches). Exactly ColourSpansAvx2's integers (bilinearWeights and the
// (p * w) >> 8 terms), so frames are bit-identical. Included by triangle_walk.cpp inside its
// anonymous namespace after triangle_walk_avx2.h (AAMRT_AVX512 and its BEGIN / END are in simd.h).
#pragma once

#if AAMRT_HAVE_AVX2

AAMRT_AVX512_BEGIN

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

// Up to eight of a span's pixels: the lanes a step gives it (1..8 from n pixels left), as a mask.
inline unsigned laneMask8(int n)
{
    return n <= 0 ? 0u : n >= 8 ? 0xFFu : (1u << n) - 1u;
}

// A triangle's colour spans two rows at a time: lanes 0-7 take eight pixels of the upper row's
// span, lanes 8-15 eight of the lower row's, so short spans (the common case: they average
// about ten pixels at 240x240) do not leave half a 16-lane step idle. Lanes past a span's end
// are masked off: they load pixel (0, 0), inside the image, and are not stored.
template <PixelFormat F>
class ColourRowPairsAvx512 {
public:
    AAMRT_AVX512 ColourRowPairsAvx512(const std::uint8_t* reference, int padded_width, std::int32_t du, std::int32_t dv)
        : origin_(reference + (std::size_t(padded_width) + 1) * 4), row_bytes_(std::size_t(padded_width) * 4),
          padded_width_(padded_width), du_(du), dv_(dv)
    {
        // Lane k: (k mod 8) * du, wrapping (only live lanes are used for loads).
        const __m512i index = _mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 0, 1, 2, 3, 4, 5, 6, 7);
        du_lanes_ = _mm512_mullo_epi32(_mm512_set1_epi32(du), index);
        dv_lanes_ = _mm512_mullo_epi32(_mm512_set1_epi32(dv), index);
    }

    // Spans a (count_a pixels from 16.16 position (u_a, v_a) into out_a) and b; either may be
    // empty (count 0).
    AAMRT_AVX512 inline void run(std::int32_t u_a, std::int32_t v_a, int count_a, std::uint8_t* out_a, std::int32_t u_b,
                                 std::int32_t v_b, int count_b, std::uint8_t* out_b) const
    {
        const std::uint8_t* const top_row = origin_;
        const std::uint8_t* const bottom_row = origin_ + row_bytes_;
        __m512i uq = _mm512_add_epi32(_mm512_mask_set1_epi32(_mm512_set1_epi32(u_a), 0xFF00, u_b), du_lanes_);
        __m512i vq = _mm512_add_epi32(_mm512_mask_set1_epi32(_mm512_set1_epi32(v_a), 0xFF00, v_b), dv_lanes_);
        const __m512i du8 = _mm512_set1_epi32(int(std::uint32_t(du_) * 8u)), dv8 = _mm512_set1_epi32(int(std::uint32_t(dv_) * 8u));
        const __m512i row_col = _mm512_set1_epi32(padded_width_ | (1 << 16)), low16 = _mm512_set1_epi32(0xFFFF);
        const __m512i byte = _mm512_set1_epi32(0xFF);
        // Word 2k of a 32-bit-lane vector is pixel k's low word: lanes 0-7 for the first lerp,
        // 8-15 for the second, each four times (128-bit lane L: pixels 2L, 2L + 1).
        const __m512i pick_first = _mm512_set_epi16(14, 14, 14, 14, 12, 12, 12, 12, 10, 10, 10, 10, 8, 8, 8, 8, 6, 6, 6, 6,
                                                    4, 4, 4, 4, 2, 2, 2, 2, 0, 0, 0, 0);
        const __m512i pick_second = _mm512_add_epi16(pick_first, _mm512_set1_epi16(16));
        const int steps = ((count_a > count_b ? count_a : count_b) + 7) >> 3;
        for (int s = 0; s < steps; ++s, count_a -= 8, count_b -= 8, out_a += 8 * bpp<F>(), out_b += 8 * bpp<F>()) {
            const unsigned live_a = laneMask8(count_a), live_b = laneMask8(count_b);
            const __m512i offset = _mm512_maskz_mov_epi32(
                __mmask16(live_a | live_b << 8),
                _mm512_madd_epi16(_mm512_or_si512(_mm512_and_si512(_mm512_srai_epi32(vq, 16), low16),
                                                  _mm512_slli_epi32(_mm512_srai_epi32(uq, 16), 16)),
                                  row_col));
            const __m512i fx = _mm512_and_si512(_mm512_srli_epi32(uq, 8), byte);
            const __m512i fy = _mm512_and_si512(_mm512_srli_epi32(vq, 8), byte);
            __m128i a = pack565Oct(lerpOct(top_row, bottom_row, _mm512_castsi512_si256(offset), octWeights(fx, fy, pick_first)));
            __m128i b = pack565Oct(
                lerpOct(top_row, bottom_row, _mm512_extracti64x4_epi64(offset, 1), octWeights(fx, fy, pick_second)));
            uq = _mm512_add_epi32(uq, du8);
            vq = _mm512_add_epi32(vq, dv8);
            if constexpr (F == PixelFormat::Rgb565Be) {
                a = _mm_or_si128(_mm_slli_epi16(a, 8), _mm_srli_epi16(a, 8));
                b = _mm_or_si128(_mm_slli_epi16(b, 8), _mm_srli_epi16(b, 8));
            }
            _mm_mask_storeu_epi16(out_a, __mmask8(live_a), a);
            _mm_mask_storeu_epi16(out_b, __mmask8(live_b), b);
        }
    }

private:
    const std::uint8_t* origin_;
    std::size_t row_bytes_;
    int padded_width_;
    std::int32_t du_, dv_;
    __m512i du_lanes_, dv_lanes_;
};

// fixedRows for the row-pair sampler: the same spans and span starts, two rows a call.
template <PixelFormat F>
AAMRT_AVX512 void fixedRowsColourAvx512(TriangleRaster::RowWalker walker, TriangleRows rows, const FixedMap& fm,
                                        const std::uint8_t* reference, int padded_width, const Frame& frame,
                                        std::uint32_t& covered)
{
    constexpr int kRowsAtOnce = 64;  // even, so pairs never straddle a batch
    const ColourRowPairsAvx512<F> pairs(reference, padded_width, fm.du, fm.dv);
    const std::int64_t ux = fm.ux, vx = fm.vx, uy = fm.uy, vy = fm.vy;
    const std::size_t stride = std::size_t(frame.stride);
    std::int64_t u_row = fm.u_row0, v_row = fm.v_row0;  // 32.32 at column 0 of the pair's first row
    std::uint8_t* row = frame.pixels + std::size_t(rows.y0) * stride;
    std::uint32_t count = 0;
    for (int y0 = rows.y0; y0 < rows.y1; y0 += kRowsAtOnce) {
        const int n = rows.y1 - y0 < kRowsAtOnce ? rows.y1 - y0 : kRowsAtOnce;
        Span row_spans[kRowsAtOnce + 1];
        walker.fill(row_spans, n);
        row_spans[n] = Span{0, 0};  // an odd batch's last row pairs with an empty one
        for (int i = 0; i < n; i += 2, u_row += 2 * uy, v_row += 2 * vy, row += 2 * stride) {
            const Span a = row_spans[i], b = row_spans[i + 1];
            const int count_a = a.x1 > a.x0 ? a.x1 - a.x0 : 0, count_b = b.x1 > b.x0 ? b.x1 - b.x0 : 0;
            count += std::uint32_t(count_a + count_b);
            // An empty second span (past the triangle's last row, maybe past the frame's) stores
            // nothing; it gets the first row's pointer so no pointer leaves the frame.
            std::uint8_t* const out_b = count_b ? row + stride + std::size_t(b.x0) * bpp<F>() : row;
            pairs.run(spanStart(u_row, ux, a.x0), spanStart(v_row, vx, a.x0), count_a, row + std::size_t(a.x0) * bpp<F>(),
                      spanStart(u_row + uy, ux, b.x0), spanStart(v_row + vy, vx, b.x0), count_b, out_b);
        }
    }
    covered += count;
}

AAMRT_AVX512_END

#endif
