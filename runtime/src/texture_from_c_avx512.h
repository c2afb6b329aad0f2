// AVX-512 (F, BW, VL) form of the texture's multiply-high accumulation for x86-64 CPUs that
// have it (checked at run time): exactly the integers of the AVX2, SSE2 and portable loops, 128
// lanes a strip, in order (sign-extending loads instead of unpacks), so frames are bit-identical.
// Included by texture_from_c.cpp inside its anonymous namespace, after texture_from_c_avx2.h.
#pragma once

#if AAMRT_HAVE_AVX2

AAMRT_AVX512_BEGIN

// 32 means in G fraction bits plus the bias, in order (the portable loop's integers).
AAMRT_AVX512 inline __m512i meanLanesAvx512(const std::uint8_t* mean, int, int, int lift, int bias)
{
    const __m512i m = _mm512_cvtepu8_epi16(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(mean)));
    return _mm512_add_epi16(_mm512_sll_epi16(m, _mm_cvtsi32_si128(lift)), _mm512_set1_epi16(std::int16_t(bias)));
}

AAMRT_AVX512 inline __m512i meanLanesAvx512(const std::uint16_t* mean, int drop, int round, int, int bias)
{
    // Q8 means rounded down to G bits in 32-bit lanes (at most 2^14 + a little), then 16 bits.
    const __m512i r = _mm512_set1_epi32(round);
    const __m128i d = _mm_cvtsi32_si128(drop);
    const __m512i lo = _mm512_srl_epi32(_mm512_add_epi32(_mm512_cvtepu16_epi32(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(mean))), r), d);
    const __m512i hi =
        _mm512_srl_epi32(_mm512_add_epi32(_mm512_cvtepu16_epi32(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(mean + 16))), r), d);
    const __m512i m = _mm512_inserti64x4(_mm512_castsi256_si512(_mm512_cvtepi32_epi16(lo)), _mm512_cvtepi32_epi16(hi), 1);
    return _mm512_add_epi16(m, _mm512_set1_epi16(std::int16_t(bias)));
}

// An 8-bit code as code * 256 (codeAs16) in 16-bit lanes: 32 codes, in order.
AAMRT_AVX512 inline __m512i codesAs16(const std::int8_t* codes)
{
    return _mm512_slli_epi16(_mm512_cvtepi8_epi16(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(codes))), 8);
}

// One block of 256 values of 8-bit codes: two strips of 128, each accumulated over all modes in
// four registers, then rounded and stored.
template <class Mean>
AAMRT_AVX512 void textureBlockAvx512(const Mean* mean, const std::int8_t* block, const std::int16_t* w, int modes,
                                     int bias, int drop, int round, int lift, int pre, int post, std::int16_t* out)
{
    constexpr int B = int(format::kTextureBlock);
    const __m128i p = _mm_cvtsi32_si128(pre), q = _mm_cvtsi32_si128(post);
    const __m512i one = _mm512_set1_epi16(std::int16_t(post));
    const __m512i limit_lo = _mm512_set1_epi16(-kTextureLimit), limit_hi = _mm512_set1_epi16(kTextureLimit);
    for (int s0 = 0; s0 < B; s0 += 128) {
        __m512i a0 = meanLanesAvx512(mean + s0, drop, round, lift, bias);
        __m512i a1 = meanLanesAvx512(mean + s0 + 32, drop, round, lift, bias);
        __m512i a2 = meanLanesAvx512(mean + s0 + 64, drop, round, lift, bias);
        __m512i a3 = meanLanesAvx512(mean + s0 + 96, drop, round, lift, bias);
        const std::int8_t* col = block + s0;
        for (int j = 0; j < modes; ++j, col += B) {
            const __m512i wj = _mm512_set1_epi16(w[j]);
            a0 = _mm512_add_epi16(a0, _mm512_mulhi_epi16(codesAs16(col), wj));
            a1 = _mm512_add_epi16(a1, _mm512_mulhi_epi16(codesAs16(col + 32), wj));
            a2 = _mm512_add_epi16(a2, _mm512_mulhi_epi16(codesAs16(col + 64), wj));
            a3 = _mm512_add_epi16(a3, _mm512_mulhi_epi16(codesAs16(col + 96), wj));
        }
        const __m512i a[4] = {a0, a1, a2, a3};
        for (int k = 0; k < 4; ++k) {
            const __m512i x = _mm512_sra_epi16(_mm512_add_epi16(_mm512_sra_epi16(a[k], p), one), q);
            _mm512_storeu_si512(out + s0 + 32 * k, _mm512_min_epi16(_mm512_max_epi16(x, limit_lo), limit_hi));
        }
    }
}

AAMRT_AVX512_END

#endif

