// AVX2 form of the texture's multiply-high accumulation, for x86-64 CPUs that have it (checked
// at run time, Renderer::init): exactly the integers of the SSE2 and portable loops, 64 lanes a
// strip instead of 32, so frames are bit-identical whichever path runs (tests/runtime/
// test_render.cpp compares them). Included by texture_from_c.cpp inside its anonymous namespace.
#pragma once

#if AAMRT_HAVE_AVX2

// ---- texture: 64 values of a block a strip, four accumulators over all modes -------------------

// The strip's mean in G fraction bits plus the bias, in the lane order of the accumulators:
// AVX2 unpacks work within 128-bit halves, so accumulator k holds values 8k..8k+7 of each half
// (lo: 0-7 | 16-23, hi: 8-15 | 24-31 of a 32-value group). The mean is unpacked the same way.
AAMRT_AVX2 inline void meanLanesAvx2(const std::uint8_t* mean, int, int, int lift, int bias, __m256i& lo, __m256i& hi)
{
    const __m256i m = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(mean)), zero = _mm256_setzero_si256();
    const __m128i shift = _mm_cvtsi32_si128(lift);
    const __m256i b = _mm256_set1_epi16(std::int16_t(bias));
    lo = _mm256_add_epi16(_mm256_sll_epi16(_mm256_unpacklo_epi8(m, zero), shift), b);
    hi = _mm256_add_epi16(_mm256_sll_epi16(_mm256_unpackhi_epi8(m, zero), shift), b);
}

// 16 Q8 means in order -> the same 16 in G fraction bits plus the bias, same order (unpack and
// pack undo each other within each half).
AAMRT_AVX2 inline __m256i meanToG(__m256i m, int drop, int round, int bias)
{
    const __m256i zero = _mm256_setzero_si256(), r = _mm256_set1_epi32(round);
    const __m128i d = _mm_cvtsi32_si128(drop);
    const __m256i l = _mm256_srl_epi32(_mm256_add_epi32(_mm256_unpacklo_epi16(m, zero), r), d);
    const __m256i h = _mm256_srl_epi32(_mm256_add_epi32(_mm256_unpackhi_epi16(m, zero), r), d);
    return _mm256_add_epi16(_mm256_packs_epi32(l, h), _mm256_set1_epi16(std::int16_t(bias)));
}

AAMRT_AVX2 inline void meanLanesAvx2(const std::uint16_t* mean, int drop, int round, int, int bias, __m256i& lo,
                                     __m256i& hi)
{
    // Q8 means, rounded down to G bits in 32-bit lanes as the SSE2 code, then put in the
    // accumulators' order: values 0-7 | 16-23 and 8-15 | 24-31.
    const __m256i a = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(mean));       // 0-7 | 8-15
    const __m256i c = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(mean + 16));  // 16-23 | 24-31
    const __m256i ga = meanToG(a, drop, round, bias), gc = meanToG(c, drop, round, bias);
    lo = _mm256_permute2x128_si256(ga, gc, 0x20);  // 0-7 | 16-23
    hi = _mm256_permute2x128_si256(ga, gc, 0x31);  // 8-15 | 24-31
}

// One block of 256 values of 8-bit codes: four strips of 64, each accumulated over all modes in
// eight registers (two 32-value groups of lo/hi), then rounded and stored in order.
template <class Mean>
AAMRT_AVX2 void textureBlockAvx2(const Mean* mean, const std::int8_t* block, const std::int16_t* w, int modes, int bias,
                                 int drop, int round, int lift, int pre, int post, std::int16_t* out)
{
    constexpr int B = int(format::kTextureBlock);
    const __m256i zero = _mm256_setzero_si256();
    const __m128i p = _mm_cvtsi32_si128(pre), q = _mm_cvtsi32_si128(post);
    const __m256i one = _mm256_set1_epi16(std::int16_t(post));
    const __m256i limit_lo = _mm256_set1_epi16(-kTextureLimit), limit_hi = _mm256_set1_epi16(kTextureLimit);
    for (int s0 = 0; s0 < B; s0 += 64) {
        // Group 0 lo, hi; group 1 lo, hi: named, not an array, so they stay in registers.
        __m256i a0, a1, a2, a3;
        meanLanesAvx2(mean + s0, drop, round, lift, bias, a0, a1);
        meanLanesAvx2(mean + s0 + 32, drop, round, lift, bias, a2, a3);
        const std::int8_t* col = block + s0;
        for (int j = 0; j < modes; ++j, col += B) {
            const __m256i wj = _mm256_set1_epi16(w[j]);
            const __m256i c0 = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(col));
            const __m256i c1 = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(col + 32));
            // An 8-bit code into the high byte of a 16-bit lane is code * 256 (codeAs16).
            a0 = _mm256_add_epi16(a0, _mm256_mulhi_epi16(_mm256_unpacklo_epi8(zero, c0), wj));
            a1 = _mm256_add_epi16(a1, _mm256_mulhi_epi16(_mm256_unpackhi_epi8(zero, c0), wj));
            a2 = _mm256_add_epi16(a2, _mm256_mulhi_epi16(_mm256_unpacklo_epi8(zero, c1), wj));
            a3 = _mm256_add_epi16(a3, _mm256_mulhi_epi16(_mm256_unpackhi_epi8(zero, c1), wj));
        }
        const __m256i a[4] = {a0, a1, a2, a3};
        for (int g = 0; g < 2; ++g) {
            __m256i v[2];
            for (int k = 0; k < 2; ++k) {
                const __m256i x = _mm256_sra_epi16(_mm256_add_epi16(_mm256_sra_epi16(a[2 * g + k], p), one), q);
                v[k] = _mm256_min_epi16(_mm256_max_epi16(x, limit_lo), limit_hi);
            }
            std::int16_t* o = out + s0 + 32 * g;
            _mm256_storeu_si256(reinterpret_cast<__m256i*>(o), _mm256_permute2x128_si256(v[0], v[1], 0x20));
            _mm256_storeu_si256(reinterpret_cast<__m256i*>(o + 16), _mm256_permute2x128_si256(v[0], v[1], 0x31));
        }
    }
}

// ---- reference image: copy runs of colour samples ---------------------------------------------

// Pixels x .. x + length - 1 of a copy run from samples first .. (copyPixels<3>'s integers):
// four pixels a step, 12 values loaded as 8 + 4, packed with saturation (the clamp to 0..255)
// and spread to R, G, B, 0 by one byte shuffle. A run (of at least four: the caller copies
// shorter ones a pixel at a time) ends with a step on its last four pixels, rewriting up to three
// with the same bytes: cheaper than a scalar tail, which took half the time (runs average 15
// pixels).
AAMRT_AVX2 inline void copyFourColourAvx2(const std::int16_t* src, std::uint8_t* dst)
{
    const __m128i spread = _mm_setr_epi8(0, 1, 2, -1, 3, 4, 5, -1, 6, 7, 8, -1, 9, 10, 11, -1);
    const __m128i a = _mm_loadu_si128(reinterpret_cast<const __m128i*>(src));
    const __m128i b = _mm_loadl_epi64(reinterpret_cast<const __m128i*>(src + 8));
    _mm_storeu_si128(reinterpret_cast<__m128i*>(dst), _mm_shuffle_epi8(_mm_packus_epi16(a, b), spread));
}

AAMRT_AVX2 inline void copyRunColourAvx2(const std::int16_t* src, int length, std::uint8_t* dst)
{
    int i = 0;
    for (; i + 4 <= length; i += 4)
        copyFourColourAvx2(src + 3 * i, dst + 4 * i);
    if (i < length)
        copyFourColourAvx2(src + 3 * (length - 4), dst + 4 * (length - 4));
}

#endif
