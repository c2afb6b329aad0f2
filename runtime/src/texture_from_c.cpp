// Stage 2 of a frame: the texture as int16 multiply-high sums over the basis codes (the
// de-normalisation folded in), then the reference image from it: copy runs and blend runs,
// clamped to 0..255. Per-ISA kernels: here (SSE2, NEON) and texture_from_c_avx2.h / _avx512.h.
#include "aamrt/format.h"
#include "aamrt/renderer.h"
#include "fixed_point.h"
#include "render_stages.h"
#include "simd.h"

#include <cmath>
#include <cstring>

namespace aamrt {

namespace {

using namespace detail;

constexpr std::int16_t kTextureLimit = 4096;  // grey levels; far beyond what 0..255 clamps to

// One block of kTextureBlock values at a time, accumulated in int16 with a multiply-high per
// term (fixed_point.h, textureFraction): the fixed trip count and the 16-bit lanes let the
// compiler vectorise it (SSE2 pmulhw, NEON smull/uzp2), 8 values an instruction.
inline std::int16_t codeAs16(std::int8_t code) { return std::int16_t(code * 256); }
inline std::int16_t codeAs16(std::int16_t code) { return code; }

#if defined(__SSE2__)
// The strip's 32 accumulators stay in four registers over all modes: per 16 codes one load, two
// unpacks (an 8-bit code into the high byte is code * 256, codeAs16), two pmulhw, two adds; the
// same wrapping int16 arithmetic as the portable loop.
inline void accumulateStrip(std::int16_t* acc, const std::int8_t* strip, const std::int16_t* w, int modes)
{
    const __m128i zero = _mm_setzero_si128();
    __m128i a[4];
    for (int k = 0; k < 4; ++k)
        a[k] = _mm_loadu_si128(reinterpret_cast<const __m128i*>(acc + 8 * k));
    for (int j = 0; j < modes; ++j) {
        const std::int8_t* col = strip + std::size_t(j) * format::kTextureBlock;
        const __m128i wj = _mm_set1_epi16(w[j]);
        const __m128i c0 = _mm_loadu_si128(reinterpret_cast<const __m128i*>(col));
        const __m128i c1 = _mm_loadu_si128(reinterpret_cast<const __m128i*>(col + 16));
        a[0] = _mm_add_epi16(a[0], _mm_mulhi_epi16(_mm_unpacklo_epi8(zero, c0), wj));
        a[1] = _mm_add_epi16(a[1], _mm_mulhi_epi16(_mm_unpackhi_epi8(zero, c0), wj));
        a[2] = _mm_add_epi16(a[2], _mm_mulhi_epi16(_mm_unpacklo_epi8(zero, c1), wj));
        a[3] = _mm_add_epi16(a[3], _mm_mulhi_epi16(_mm_unpackhi_epi8(zero, c1), wj));
    }
    for (int k = 0; k < 4; ++k)
        _mm_storeu_si128(reinterpret_cast<__m128i*>(acc + 8 * k), a[k]);
}

inline void accumulateStrip(std::int16_t* acc, const std::int16_t* strip, const std::int16_t* w, int modes)
{
    __m128i a[4];
    for (int k = 0; k < 4; ++k)
        a[k] = _mm_loadu_si128(reinterpret_cast<const __m128i*>(acc + 8 * k));
    for (int j = 0; j < modes; ++j) {
        const std::int16_t* col = strip + std::size_t(j) * format::kTextureBlock;
        const __m128i wj = _mm_set1_epi16(w[j]);
        for (int k = 0; k < 4; ++k)
            a[k] = _mm_add_epi16(a[k], _mm_mulhi_epi16(_mm_loadu_si128(reinterpret_cast<const __m128i*>(col + 8 * k)), wj));
    }
    for (int k = 0; k < 4; ++k)
        _mm_storeu_si128(reinterpret_cast<__m128i*>(acc + 8 * k), a[k]);
}

// The start of 8 accumulators: the mean in G fraction bits plus the bias, as the portable loop.
inline __m128i meanLanes(const std::uint8_t* mean, int /*drop*/, int /*round*/, int lift, int bias)
{
    const __m128i m = _mm_unpacklo_epi8(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(mean)), _mm_setzero_si128());
    return _mm_add_epi16(_mm_sll_epi16(m, _mm_cvtsi32_si128(lift)), _mm_set1_epi16(std::int16_t(bias)));
}

inline __m128i meanLanes(const std::uint16_t* mean, int drop, int round, int /*lift*/, int bias)
{
    // Q8 means up to 65535: rounded down to G bits in 32-bit lanes, then at most 2^14 + a little.
    const __m128i zero = _mm_setzero_si128(), m = _mm_loadu_si128(reinterpret_cast<const __m128i*>(mean));
    const __m128i r = _mm_set1_epi32(round), d = _mm_cvtsi32_si128(drop);
    const __m128i lo = _mm_srl_epi32(_mm_add_epi32(_mm_unpacklo_epi16(m, zero), r), d);
    const __m128i hi = _mm_srl_epi32(_mm_add_epi32(_mm_unpackhi_epi16(m, zero), r), d);
    return _mm_add_epi16(_mm_packs_epi32(lo, hi), _mm_set1_epi16(std::int16_t(bias)));
}

// One strip of 32 values in SSE2, start to finish: the same integers as textureKernel's loops.
template <class Code, class Mean>
void stripSse2(const Mean* mean, const Code* strip, const std::int16_t* w, int modes, int bias, int drop, int round,
               int lift, int pre, int post, std::int16_t* out)
{
    alignas(16) std::int16_t acc[32];
    for (int k = 0; k < 4; ++k)
        _mm_store_si128(reinterpret_cast<__m128i*>(acc + 8 * k), meanLanes(mean + 8 * k, drop, round, lift, bias));
    accumulateStrip(acc, strip, w, modes);
    const __m128i p = _mm_cvtsi32_si128(pre), q = _mm_cvtsi32_si128(post), one = _mm_set1_epi16(std::int16_t(post));
    const __m128i lo = _mm_set1_epi16(-kTextureLimit), hi = _mm_set1_epi16(kTextureLimit);
    for (int k = 0; k < 4; ++k) {
        const __m128i a = _mm_load_si128(reinterpret_cast<const __m128i*>(acc + 8 * k));
        const __m128i v = _mm_sra_epi16(_mm_add_epi16(_mm_sra_epi16(a, p), one), q);
        _mm_storeu_si128(reinterpret_cast<__m128i*>(out + 8 * k), _mm_min_epi16(_mm_max_epi16(v, lo), hi));
    }
}
#endif
#include "texture_from_c_avx2.h"
#include "texture_from_c_avx512.h"

#if defined(__ARM_NEON) && !defined(__SSE2__)
// The board's form of the strip's accumulation over all modes (8-bit codes), 32 accumulators in
// four registers. SQDMULH returns (2 * a * b) >> 16; with a = code << 7 that is exactly
// (code * 256 * w) >> 16, codeAs16's multiply-high, and never saturates (|code << 7| <= 16256).
// Per 16 codes: one load, two widening shifts, two multiplies, two adds.
inline void accumulateStripNeon(std::int16_t* acc, const std::int8_t* strip, const std::int16_t* w, int modes)
{
    int16x8_t a0 = vld1q_s16(acc), a1 = vld1q_s16(acc + 8), a2 = vld1q_s16(acc + 16), a3 = vld1q_s16(acc + 24);
    for (int j = 0; j < modes; ++j) {
        const std::int8_t* col = strip + std::size_t(j) * format::kTextureBlock;
        const int16x8_t wj = vdupq_n_s16(w[j]);
        const int8x16_t c0 = vld1q_s8(col), c1 = vld1q_s8(col + 16);
        a0 = vaddq_s16(a0, vqdmulhq_s16(vshll_n_s8(vget_low_s8(c0), 7), wj));
        a1 = vaddq_s16(a1, vqdmulhq_s16(vshll_n_s8(vget_high_s8(c0), 7), wj));
        a2 = vaddq_s16(a2, vqdmulhq_s16(vshll_n_s8(vget_low_s8(c1), 7), wj));
        a3 = vaddq_s16(a3, vqdmulhq_s16(vshll_n_s8(vget_high_s8(c1), 7), wj));
    }
    vst1q_s16(acc, a0), vst1q_s16(acc + 8, a1), vst1q_s16(acc + 16, a2), vst1q_s16(acc + 24, a3);
}
#endif

template <class Code, class Mean>
void textureKernel(const Mean* mean, const Code* basis, const std::int16_t* w, int modes, int blocks, int fraction,
                   int mean_fraction, Kernels kernels, std::int16_t* out)
{
    constexpr int B = int(format::kTextureBlock);
    constexpr int S = 32;  // a strip of accumulators small enough to stay in SIMD registers over all modes
    // Each multiply-high floors (on average half a unit low): start half a unit per mode higher.
    const int bias = modes / 2;
    const int drop = mean_fraction ? 8 - fraction : 0, round = drop ? (1 << drop) >> 1 : 0;
    const int lift = mean_fraction ? 0 : fraction;
    const int pre = fraction > 0 ? fraction - 1 : 0, post = fraction > 0 ? 1 : 0;
    for (int b = 0; b < blocks; ++b) {
        const Mean* mb = mean + std::size_t(b) * B;
        const Code* block = basis + std::size_t(b) * modes * B;
        std::int16_t* ob = out + std::size_t(b) * B;
#if AAMRT_HAVE_AVX2
        if constexpr (sizeof(Code) == 1) {
            if (kernels.avx512) {
                textureBlockAvx512(mb, block, w, modes, bias, drop, round, lift, pre, post, ob);
                continue;
            }
            if (kernels.avx2) {
                textureBlockAvx2(mb, block, w, modes, bias, drop, round, lift, pre, post, ob);
                continue;
            }
        }
#endif
        for (int s0 = 0; s0 < B; s0 += S) {
#if defined(__SSE2__)
            if (kernels.simd) {
                stripSse2(mb + s0, block + s0, w, modes, bias, drop, round, lift, pre, post, ob + s0);
                continue;
            }
#endif
            std::int16_t acc[S];
            for (int k = 0; k < S; ++k)  // mean in G fraction bits (a Q8 mean rounded down to G)
                acc[k] = std::int16_t((((int(mb[s0 + k]) + round) >> drop) << lift) + bias);
#if defined(__ARM_NEON) && !defined(__SSE2__)
            if (sizeof(Code) == 1 && kernels.simd)
                accumulateStripNeon(acc, reinterpret_cast<const std::int8_t*>(block + s0), w, modes);
            else
#endif
            for (int j = 0; j < modes; ++j) {
                const Code* col = block + std::size_t(j) * B + s0;
                const std::int16_t wj = w[j];  // int16 x int16: the compiler's multiply-high pattern
                for (int k = 0; k < S; ++k)
                    acc[k] = std::int16_t(acc[k] + std::int16_t((std::int32_t(codeAs16(col[k])) * wj) >> 16));
            }
            // Round to grey levels in int16 (so it vectorises): ((acc >> (G - 1)) + 1) >> 1.
            for (int k = 0; k < S; ++k) {
                const std::int16_t v = std::int16_t((std::int16_t(acc[k] >> pre) + post) >> post);
                ob[s0 + k] = v < -kTextureLimit ? std::int16_t(-kTextureLimit) : (v > kTextureLimit ? std::int16_t(kTextureLimit) : v);
            }
        }
    }
}

template <class Code>
void textureDispatchMean(const Model& model, const Code* basis, const std::int16_t* w, int fraction, Kernels kernels,
                         std::int16_t* out)
{
    const auto& s = model.sections();
    const int blocks = int(s.texture_length / format::kTextureBlock);
    if (model.textureMeanBits() == 8)
        textureKernel(static_cast<const std::uint8_t*>(s.texture_mean), basis, w, model.modeCount(), blocks, fraction, 0,
                      kernels, out);
    else
        textureKernel(static_cast<const std::uint16_t*>(s.texture_mean), basis, w, model.modeCount(), blocks, fraction,
                      8, kernels, out);
}

// ---- reference image ---------------------------------------------------------------------------

inline std::uint8_t toGrey(std::int32_t v)
{
    return std::uint8_t(v < 0 ? 0 : (v > 255 ? 255 : v));
}

// Runs of consecutive samples onto consecutive pixels of a row: a clamping copy that
// vectorises (dense sampling is nearly all runs; border pixels are runs of one).
template <int C>
void copyPixels(const std::uint8_t* table, std::uint32_t count, const std::int16_t* texture, [[maybe_unused]] std::size_t texture_length,
                std::uint8_t* reference, int padded_width, Kernels kernels)
{
    for (std::uint32_t i = 0; i < count; ++i) {
        const std::uint8_t* e = table + i * format::kCopyRunBytes;
        std::uint16_t x, y, length;
        std::uint32_t sample;
        std::memcpy(&x, e, 2);
        std::memcpy(&y, e + 2, 2);
        std::memcpy(&length, e + 4, 2);
        std::memcpy(&sample, e + 8, 4);
        std::uint8_t* dst = reference + (std::size_t(y + 1) * padded_width + x + 1) * kRefBytes<C>;
        const std::int16_t* src = texture + std::size_t(sample) * C;
        if constexpr (C == 1) {
            // Grey: eight values a step, clamped by a saturating pack; the rest one by one.
            int i = 0;
#if defined(__SSE2__)
            for (; kernels.simd && i + 8 <= int(length); i += 8) {
                const __m128i v = _mm_loadu_si128(reinterpret_cast<const __m128i*>(src + i));
                _mm_storel_epi64(reinterpret_cast<__m128i*>(dst + i), _mm_packus_epi16(v, v));
            }
#elif defined(__ARM_NEON)
            for (; kernels.simd && i + 8 <= int(length); i += 8)
                vst1_u8(dst + i, vqmovun_s16(vld1q_s16(src + i)));
#endif
            for (; i < int(length); ++i)
                dst[i] = toGrey(src[i]);
            continue;
        }
#if AAMRT_HAVE_AVX2
        if (C == 3 && kernels.avx2 && length >= 4) {  // shorter runs (the border's): below, a pixel a step
            copyRunColourAvx2(src, length, dst);
            continue;
        }
#endif
#if defined(__SSE2__)
        // Colour: one 4-value load per pixel (R, G, B and the next value, dropped), a saturating
        // pack (the clamp to 0..255) and a 4-byte store with X = 0. The load's fourth value must
        // lie inside the texture, so a run ending at the texture's last value goes the portable way.
        if (C == 3 && kernels.simd && (std::size_t(sample) + length) * 3 < texture_length) {
            for (int i = 0; i < int(length); ++i) {
                const __m128i v = _mm_loadl_epi64(reinterpret_cast<const __m128i*>(src + 3 * i));
                const std::uint32_t rgb = std::uint32_t(_mm_cvtsi128_si32(_mm_packus_epi16(v, v))) & 0x00FFFFFFu;
                std::memcpy(dst + 4 * i, &rgb, 4);
            }
            continue;
        }
#elif defined(__ARM_NEON)
        // Colour: eight pixels a step, de-interleaved by the load (R, G, B), clamped by the
        // saturating narrow and interleaved with X = 0 by the store; the rest one by one below.
        if (C == 3 && kernels.simd) {
            int i = 0;
            for (; i + 8 <= int(length); i += 8) {
                const int16x8x3_t v = vld3q_s16(src + 3 * i);
                uint8x8x4_t o;
                o.val[0] = vqmovun_s16(v.val[0]), o.val[1] = vqmovun_s16(v.val[1]), o.val[2] = vqmovun_s16(v.val[2]);
                o.val[3] = vdup_n_u8(0);
                vst4_u8(dst + 4 * i, o);
            }
            for (; i < int(length); ++i)
                for (int c = 0; c < C; ++c)
                    dst[i * 4 + c] = toGrey(src[i * C + c]);
            continue;
        }
#endif
        for (int i = 0; i < int(length); ++i)
            for (int c = 0; c < C; ++c)
                dst[i * kRefBytes<C> + c] = toGrey(src[i * C + c]);
    }
}

// Blend runs: pixel (x + i, y) of a run takes entry first + i, {triangle, w0, w1} with
// w2 = 32768 - w0 - w1, the triangle three sample indices (I = the file's index type). The same
// integers as version 1's per-pixel table, so the pixels are bit-identical.
template <int C, class I>
void blendRuns(const Model::Sections& m, const std::int16_t* texture, std::uint8_t* reference, int padded_width)
{
    constexpr std::size_t kEntryBytes = sizeof(I) + 4;
    for (std::uint32_t r = 0; r < m.blend_run_count; ++r) {
        const std::uint8_t* run = m.blend_runs + std::size_t(r) * format::kBlendRunBytes;
        std::uint16_t x, y, length;
        std::uint32_t first;
        std::memcpy(&x, run, 2);
        std::memcpy(&y, run + 2, 2);
        std::memcpy(&length, run + 4, 2);
        std::memcpy(&first, run + 8, 4);
        std::uint8_t* dst = reference + (std::size_t(y + 1) * padded_width + x + 1) * kRefBytes<C>;
        const std::uint8_t* e = m.blend_entries + std::size_t(first) * kEntryBytes;
        for (int i = 0; i < int(length); ++i, e += kEntryBytes, dst += kRefBytes<C>) {
            I triangle;
            std::uint16_t w0, w1;
            std::memcpy(&triangle, e, sizeof(I));
            std::memcpy(&w0, e + sizeof(I), 2);
            std::memcpy(&w1, e + sizeof(I) + 2, 2);
            const std::int32_t w2 = std::int32_t(format::kWeightOne) - w0 - w1;  // >= 0: checked at load
            I s[3];
            std::memcpy(s, m.blend_triangles + std::size_t(triangle) * 3 * sizeof(I), sizeof s);
            for (int c = 0; c < C; ++c) {
                // |texture| <= 4096 and the weights sum to 2^15: no overflow.
                const std::int32_t v = w0 * texture[std::size_t(s[0]) * C + c] + w1 * texture[std::size_t(s[1]) * C + c] +
                                       w2 * texture[std::size_t(s[2]) * C + c];
                dst[c] = toGrey((v + std::int32_t(format::kWeightOne / 2)) >> 15);
            }
        }
    }
}

template <int C>
void blendPixels(const Model::Sections& m, const std::int16_t* texture, std::uint8_t* reference, int padded_width)
{
    if (m.blend_index_bits == 16)
        blendRuns<C, std::uint16_t>(m, texture, reference, padded_width);
    else
        blendRuns<C, std::uint32_t>(m, texture, reference, padded_width);
}

}  // namespace

void Renderer::computeTexture()
{
    const auto& s = model_->sections();
    if (model_->textureBasisBits() == 8)
        textureDispatchMean(*model_, static_cast<const std::int8_t*>(s.texture_basis), texture_weights_,
                            texture_fraction_, kernelsOf(avx512_, avx2_, simd_), texture_);
    else
        textureDispatchMean(*model_, static_cast<const std::int16_t*>(s.texture_basis), texture_weights_,
                            texture_fraction_, kernelsOf(avx512_, avx2_, simd_), texture_);
}

void Renderer::applyLight(const Light& light)
{
    // Q12 fixed point: |texture| <= 4096 and gain <= 16, so the product stays below 2^28 and the
    // offset (at most 128 * 16 + 512 grey levels) adds below 2^24; the result is held to +-4096
    // again, the bound the blend's accumulators are sized for.
    constexpr int kShift = 12;
    const int channels = model_->channels() == 1 ? 1 : 3;
    std::int32_t gain[3], offset[3];
    bool identity = true;
    for (int ch = 0; ch < channels; ++ch) {
        gain[ch] = std::int32_t(std::lround(double(light.gain[ch]) * (1 << kShift)));
        // gain (v - 128) + 128 + offset = gain v + (128 (1 - gain) + offset), and a half for rounding.
        offset[ch] = std::int32_t(std::lround((128.0 * (1.0 - double(light.gain[ch])) + double(light.offset[ch])) * (1 << kShift))) +
                     (1 << (kShift - 1));
        identity = identity && gain[ch] == (1 << kShift) && offset[ch] == (1 << (kShift - 1));
    }
    if (identity)  // the model's own light: the pixels stay exactly as render() without it draws
        return;
    const std::size_t length = model_->sections().texture_length;
    auto lit = [](std::int32_t v, std::int32_t g, std::int32_t o) {
        const std::int32_t r = (v * g + o) >> kShift;
        return std::int16_t(r > 4096 ? 4096 : r < -4096 ? -4096 : r);
    };
    if (channels == 1) {
        for (std::size_t i = 0; i < length; ++i)
            texture_[i] = lit(texture_[i], gain[0], offset[0]);
        return;
    }
    for (std::size_t i = 0; i + 3 <= length; i += 3)
        for (int ch = 0; ch < 3; ++ch)
            texture_[i + ch] = lit(texture_[i + ch], gain[ch], offset[ch]);
}

void Renderer::fillReference()
{
    const auto& s = model_->sections();
    const int pw = model_->referenceWidth() + 2;
    if (model_->channels() == 1) {
        copyPixels<1>(s.copy_pixels, s.copy_count, texture_, s.texture_length, reference_, pw, kernelsOf(avx512_, avx2_, simd_));
        blendPixels<1>(s, texture_, reference_, pw);
    } else {
        copyPixels<3>(s.copy_pixels, s.copy_count, texture_, s.texture_length, reference_, pw, kernelsOf(avx512_, avx2_, simd_));
        blendPixels<3>(s, texture_, reference_, pw);
    }
}

}  // namespace aamrt
