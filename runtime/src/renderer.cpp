// The per-frame path: mode weights -> shape and texture (integer dot products) -> reference
// image -> piecewise-affine warp into the frame. Everything lives in the arena carved by init().
#include "aamrt/renderer.h"

#include "aamrt/format.h"
#include "aamrt/raster.h"
#include "fixed_point.h"

#include <cmath>
#include <cstring>
#include <type_traits>
#include <utility>

#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>  // SSE2 always; the AVX2 kernels (avx2_spans.h) only when the CPU has it
#define AAMRT_HAVE_AVX2 1
#elif defined(__SSE2__)
#include <emmintrin.h>
#elif defined(__ARM_NEON)
#include <arm_neon.h>
#endif

namespace aamrt {

namespace {

constexpr std::size_t kAlign = 16;
constexpr std::int16_t kTextureLimit = 4096;  // grey levels; far beyond what 0..255 clamps to
constexpr int kMaxFrameSide = 8192;
// Placed points further out than this (pixels) are not drawn: it keeps the int64 edge functions
// of the rasterizer far from overflow whatever the pose.
constexpr float kMaxPlacedCoordinate = float(1 << 20);

std::size_t alignUp(std::size_t v) { return (v + kAlign - 1) / kAlign * kAlign; }

struct ArenaLayout {
    std::size_t shape_weights, texture_weights, shape, placed, far, texture, reference, total;
};

ArenaLayout layout(const Model& model)
{
    const std::size_t m = std::size_t(model.modeCount()), n = std::size_t(model.pointCount());
    const std::size_t ref = std::size_t(model.referenceWidth() + 2) * std::size_t(model.referenceHeight() + 2) *
                            std::size_t(model.channels() == 1 ? 1 : 4);
    ArenaLayout l{};
    std::size_t at = 0;
    auto take = [&](std::size_t bytes) {
        const std::size_t here = at;
        at += alignUp(bytes);
        return here;
    };
    l.shape_weights = take(4 * m);
    l.texture_weights = take(2 * m);
    l.shape = take(4 * 2 * n);
    l.placed = take(8 * 2 * n);
    l.far = take(n);
    l.texture = take(2 * std::size_t(model.sections().texture_length));
    l.reference = take(ref);
    l.total = at;
    return l;
}

// Which hand-written kernels a render uses (Renderer::setSimd): the AVX-512 and AVX2 forms
// (x86-64 CPUs that have them), the SSE2 / NEON forms, or none (the portable code, which
// defines the integers). AVX-512 implies AVX2.
struct Kernels {
    bool avx512 = false, avx2 = false, simd = true;
};

Kernels kernelsOf(bool avx512, bool avx2, Renderer::Simd simd) { return {avx512, avx2, simd != Renderer::Simd::None}; }

// ---- linear parts: value_i = mean_i + sum_j code_ij * w_j / 2^F --------------------------------

template <class Code>
void shapeKernel(const std::int32_t* mean, const Code* basis, const std::int32_t* w, int modes, int length, int shift,
                 float* out)
{
    const double unit = 1.0 / double(std::int64_t(1) << shift);
    for (int i = 0; i < length; ++i) {
        std::int64_t acc = std::int64_t(mean[i]) * (std::int64_t(1) << (shift - format::kShapeMeanFractionBits));
        for (int j = 0; j < modes; ++j)
            acc += std::int64_t(basis[std::size_t(j) * length + i]) * w[j];
        out[i] = float(double(acc) * unit);
    }
}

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

#include "avx2_texture.h"
#include "avx512_texture.h"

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

// Bytes a reference-image pixel takes: grey 1; colour 4 (R, G, B, 0) so one 32-bit load
// fetches a pixel for the bilinear sample.
template <int C>
constexpr int kRefBytes = C == 1 ? 1 : 4;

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

// ---- pixels ------------------------------------------------------------------------------------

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

// Bilinear interpolation with weights in 1/65536 (w00 capped at 65535 so every weight fits 16
// bits): each term is (p * w) >> 8, the sum rounded >> 8. SSE2 and NEON compute exactly these
// integers for the four channels of a colour pixel at once; the scalar code is the definition.
// The four weights packed in two words as the SIMD code loads them: top = w00 | w01 << 16,
// bottom = w10 | w11 << 16.
struct Weights {
    std::uint32_t top, bottom;
    std::uint32_t w00() const { return top & 0xFFFF; }
    std::uint32_t w01() const { return top >> 16; }
    std::uint32_t w10() const { return bottom & 0xFFFF; }
    std::uint32_t w11() const { return bottom >> 16; }
};

inline Weights bilinearWeights(std::int32_t u, std::int32_t v)
{
    const std::uint32_t fx = (std::uint32_t(u) >> 8) & 0xFF, fy = (std::uint32_t(v) >> 8) & 0xFF;
    std::uint32_t w00 = (256 - fx) * (256 - fy);
    w00 -= w00 >> 16;  // 65536 (fx = fy = 0) -> 65535, so it fits 16 bits
    return {w00 | (fx * (256 - fy)) << 16, ((256 - fx) * fy) | (fx * fy) << 16};
}

inline std::uint32_t lerpGrey(std::uint32_t p00, std::uint32_t p01, std::uint32_t p10, std::uint32_t p11, const Weights& w)
{
    return (((p00 * w.w00()) >> 8) + ((p01 * w.w01()) >> 8) + ((p10 * w.w10()) >> 8) + ((p11 * w.w11()) >> 8) + 128) >> 8;
}

// p0: the top-left neighbour's 4 bytes, p1: the bottom-left's; returns R | G << 8 | B << 16.
inline std::uint32_t lerpRgb(const std::uint8_t* p0, const std::uint8_t* p1, const Weights& w)
{
#if defined(__SSE2__)
    std::uint32_t q[4];
    std::memcpy(&q[0], p0, 4), std::memcpy(&q[1], p0 + 4, 4), std::memcpy(&q[2], p1, 4), std::memcpy(&q[3], p1 + 4, 4);
    const __m128i zero = _mm_setzero_si128();
    // Bytes into the high halves of 16-bit lanes: p << 8, so the multiply-high gives (p * w) >> 8.
    // Lanes 0-3 hold the left neighbour, lanes 4-7 the right one (top row, then bottom row).
    const __m128i top = _mm_unpacklo_epi8(zero, _mm_unpacklo_epi32(_mm_cvtsi32_si128(int(q[0])), _mm_cvtsi32_si128(int(q[1]))));
    const __m128i bottom =
        _mm_unpacklo_epi8(zero, _mm_unpacklo_epi32(_mm_cvtsi32_si128(int(q[2])), _mm_cvtsi32_si128(int(q[3]))));
    __m128i wt = _mm_cvtsi32_si128(int(w.top));
    __m128i wb = _mm_cvtsi32_si128(int(w.bottom));
    wt = _mm_unpacklo_epi16(wt, wt);  // w00 w00 w01 w01
    wb = _mm_unpacklo_epi16(wb, wb);
    wt = _mm_unpacklo_epi32(wt, wt);  // lanes 0-3: w00, lanes 4-7: w01
    wb = _mm_unpacklo_epi32(wb, wb);
    __m128i sum = _mm_add_epi16(_mm_mulhi_epu16(top, wt), _mm_mulhi_epu16(bottom, wb));
    sum = _mm_add_epi16(sum, _mm_srli_si128(sum, 8));
    sum = _mm_srli_epi16(_mm_add_epi16(sum, _mm_set1_epi16(128)), 8);
    return std::uint32_t(_mm_cvtsi128_si32(_mm_packus_epi16(sum, zero)));
#elif defined(__ARM_NEON)
    const uint16x8_t top = vmovl_u8(vld1_u8(p0)), bottom = vmovl_u8(vld1_u8(p1));
    uint16x4_t sum = vshrn_n_u32(vmull_n_u16(vget_low_u16(top), std::uint16_t(w.w00())), 8);
    sum = vadd_u16(sum, vshrn_n_u32(vmull_n_u16(vget_high_u16(top), std::uint16_t(w.w01())), 8));
    sum = vadd_u16(sum, vshrn_n_u32(vmull_n_u16(vget_low_u16(bottom), std::uint16_t(w.w10())), 8));
    sum = vadd_u16(sum, vshrn_n_u32(vmull_n_u16(vget_high_u16(bottom), std::uint16_t(w.w11())), 8));
    const uint8x8_t bytes = vmovn_u16(vcombine_u16(vshr_n_u16(vadd_u16(sum, vdup_n_u16(128)), 8), vdup_n_u16(0)));
    return vget_lane_u32(vreinterpret_u32_u8(bytes), 0);
#else
    std::uint32_t out = 0;
    for (int c = 0; c < 3; ++c)
        out |= lerpGrey(p0[c], p0[4 + c], p1[c], p1[4 + c], w) << (8 * c);
    return out;
#endif
}

// Bilinear sample at (u, v) in 16.16 reference-frame pixels, already clamped to [-1, W) x [-1, H):
// the one-pixel zero border of the reference image makes every neighbour addressable.
template <int C, PixelFormat F>
inline void sampleAt(const std::uint8_t* reference, int padded_width, std::uint32_t offset, Weights w, std::uint8_t* out)
{
    const std::uint8_t* p0 = reference + std::size_t(offset) * kRefBytes<C>;
    const std::uint8_t* p1 = p0 + std::size_t(padded_width) * kRefBytes<C>;
    if constexpr (C == 1) {
        putGrey<F>(out, lerpGrey(p0[0], p0[1], p1[0], p1[1], w));
    } else {
        putRgb<F>(out, lerpRgb(p0, p1, w));
    }
}

inline std::uint32_t referenceOffset(std::int32_t u, std::int32_t v, int padded_width)
{
    return std::uint32_t(((v >> 16) + 1) * padded_width + (u >> 16) + 1);
}

template <int C, PixelFormat F>
inline void samplePut(const std::uint8_t* reference, int padded_width, std::int32_t u, std::int32_t v, std::uint8_t* out)
{
    sampleAt<C, F>(reference, padded_width, referenceOffset(u, v, padded_width), bilinearWeights(u, v), out);
}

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

// A run of pixels inside the reference image, in batches: first the offsets and weights of a
// batch (a plain loop the compiler vectorises), then the gathers and interpolations.
template <int C, PixelFormat F>
void sampleRun(const std::uint8_t* reference, int padded_width, std::int32_t u, std::int32_t v, std::int32_t du,
               std::int32_t dv, int count, std::uint8_t* out)
{
    constexpr int kBatch = 64;
    std::uint32_t offset[kBatch], top[kBatch], bottom[kBatch];
    for (int start = 0; start < count; start += kBatch) {
        const int n = count - start < kBatch ? count - start : kBatch;
        for (int i = 0; i < n; ++i) {
            // |i * du| stays below the reference image's size in 16.16: the caller checked both ends.
            const std::int32_t ui = u + i * du, vi = v + i * dv;
            offset[i] = std::uint32_t(((vi >> 16) + 1) * padded_width + (ui >> 16) + 1);
            const std::uint32_t fx = std::uint32_t(ui >> 8) & 0xFF, fy = std::uint32_t(vi >> 8) & 0xFF;
            const std::uint32_t gx = 256 - fx, gy = 256 - fy;
            std::uint32_t w00 = gx * gy;
            w00 -= w00 >> 16;
            top[i] = w00 | ((fx * gy) << 16);
            bottom[i] = (gx * fy) | ((fx * fy) << 16);
        }
        for (int i = 0; i < n; ++i, out += bpp<F>())
            sampleAt<C, F>(reference, padded_width, offset[i], {top[i], bottom[i]}, out);
        u += n * du;
        v += n * dv;
    }
}

#include "neon_spans.h"

struct Affine {
    double ux, uy, u0, vx, vy, v0;  // u = ux * X + uy * Y + u0 (reference pixels from output pixels)
};

// The map in fixed point for the common triangle, anchored at the triangle's first row so the
// numbers stay small: u(X, Y) = (u_row0 + ux * X + uy * (Y - y0)) / 2^32 reference pixels.
struct FixedMap {
    std::int64_t ux, uy, u_row0, vx, vy, v_row0;  // 1/2^32 reference pixel
    std::int32_t du, dv;                          // per output column, 16.16
};

// True when every covered pixel of the triangle samples well inside the reference image, so its
// spans need no clamp: the covered centres lie in the snapped output triangle, which the map
// takes exactly onto the reference triangle; the fixed-point walk strays from the exact position
// by under 0.07 pixel over a span of 8192 columns. So the reference triangle must lie in
// [-0.5, W - 0.5] x [-0.5, H - 0.5], inside the sampler's [-1, W) x [-1, H). The slopes are bounded
// so the 16.16 steps and 32.32 products cannot overflow (an output triangle squeezed to a sliver
// takes the clamped path instead).
bool fixedMap(const Affine& map, const float* r0, const float* r1, const float* r2, int ref_w, int ref_h, int y0,
              FixedMap& f)
{
    auto inside = [](float p, int side) { return p >= -0.5f && p <= float(side) - 0.5f; };
    if (!(inside(r0[0], ref_w) && inside(r1[0], ref_w) && inside(r2[0], ref_w) && inside(r0[1], ref_h) &&
          inside(r1[1], ref_h) && inside(r2[1], ref_h)))
        return false;
    constexpr double kMaxSlope = 4096.0, kMaxStart = double(1 << 30), one = 4294967296.0;
    const double u_row0 = map.uy * y0 + map.u0, v_row0 = map.vy * y0 + map.v0;
    if (!(std::fabs(map.ux) < kMaxSlope && std::fabs(map.uy) < kMaxSlope && std::fabs(map.vx) < kMaxSlope &&
          std::fabs(map.vy) < kMaxSlope && std::fabs(u_row0) < kMaxStart && std::fabs(v_row0) < kMaxStart))
        return false;
    f.ux = std::llrint(map.ux * one), f.uy = std::llrint(map.uy * one), f.u_row0 = std::llrint(u_row0 * one);
    f.vx = std::llrint(map.vx * one), f.vy = std::llrint(map.vy * one), f.v_row0 = std::llrint(v_row0 * one);
    // Rounded to 16.16 (|slope| < 2^12, so |du| < 2^28).
    f.du = std::int32_t((f.ux + (1 << 15)) >> 16), f.dv = std::int32_t((f.vx + (1 << 15)) >> 16);
    return true;
}

// A span's first reference position from its row's 32.32 value at column 0 and the per-column
// slope: 32.32 to 16.16 by an arithmetic shift (floor), within 2^-16 of the exact start.
inline std::int32_t spanStart(std::int64_t row, std::int64_t slope, int x0)
{
    return std::int32_t((row + slope * x0) >> 16);
}

// The portable sampler (sampleRun) in the interface of the SIMD ones.
template <int C, PixelFormat F>
struct PortableSpans {
    const std::uint8_t* reference;
    int padded_width;
    std::int32_t du, dv;
    void run(std::int32_t u, std::int32_t v, int count, std::uint8_t* out) const
    {
        sampleRun<C, F>(reference, padded_width, u, v, du, dv, count, out);
    }
};

// A triangle on the fixed-point path: row by row, each span's start from the row's 32.32
// position, then `spans` samples it. One loop for every sampler, chosen once a triangle (not
// tested again per span); always inlined, so an AVX2 caller compiles it, and the AVX2 sampler
// inside it, as AVX2 code.
template <PixelFormat F, class Spans>
inline __attribute__((always_inline)) void fixedRows(TriangleRaster::RowWalker walker, TriangleRows rows,
                                                     const FixedMap& fm, const Spans& spans, const Frame& frame,
                                                     std::uint32_t& covered)
{
    constexpr int kRowsAtOnce = 64;
    // Locals: the frame's bytes may alias anything, so members read through references would be
    // reloaded after every span.
    const std::int64_t ux = fm.ux, vx = fm.vx, uy = fm.uy, vy = fm.vy;
    const std::size_t stride = std::size_t(frame.stride);
    std::int64_t u_row = fm.u_row0, v_row = fm.v_row0;  // 32.32 at column 0 of row y
    std::uint8_t* row = frame.pixels + std::size_t(rows.y0) * stride;
    std::uint32_t count = 0;
    for (int y0 = rows.y0; y0 < rows.y1; y0 += kRowsAtOnce) {
        const int n = rows.y1 - y0 < kRowsAtOnce ? rows.y1 - y0 : kRowsAtOnce;
        Span row_spans[kRowsAtOnce];
        walker.fill(row_spans, n);
        for (int i = 0; i < n; ++i, u_row += uy, v_row += vy, row += stride) {
            const Span span = row_spans[i];
            if (span.x0 >= span.x1)
                continue;
            count += std::uint32_t(span.x1 - span.x0);
            spans.run(spanStart(u_row, ux, span.x0), spanStart(v_row, vx, span.x0), span.x1 - span.x0,
                      row + std::size_t(span.x0) * bpp<F>());
        }
    }
    covered += count;
}

// A triangle whose reference triangle touches the border, or an extreme map: every position in
// double (as the float renderer), clamped to [-1, W) x [-1, H).
template <int C, PixelFormat F>
void clampedRows(TriangleRaster::RowWalker walker, TriangleRows rows, const Affine& map, const std::uint8_t* reference,
                 int ref_w, int ref_h, const Frame& frame, std::uint32_t& covered)
{
    const int padded_width = ref_w + 2;
    const double one = 65536.0;
    const double u_lo = -1.0, u_hi = double(ref_w) - 1.0 / one, v_lo = -1.0, v_hi = double(ref_h) - 1.0 / one;
    for (int y = rows.y0; y < rows.y1; ++y, walker.next()) {
        const Span span = walker.span();
        if (span.x0 >= span.x1)
            continue;
        covered += std::uint32_t(span.x1 - span.x0);
        std::uint8_t* out = frame.pixels + std::size_t(y) * frame.stride + std::size_t(span.x0) * bpp<F>();
        for (int x = span.x0; x < span.x1; ++x, out += bpp<F>()) {
            double u = map.ux * x + map.uy * y + map.u0, v = map.vx * x + map.vy * y + map.v0;
            u = u < u_lo ? u_lo : (u > u_hi ? u_hi : u);
            v = v < v_lo ? v_lo : (v > v_hi ? v_hi : v);
            if (!(u == u))  // NaN cannot come from finite inputs, but never index with it
                u = u_lo;
            if (!(v == v))
                v = v_lo;
            samplePut<C, F>(reference, padded_width, std::int32_t(std::lrint(u * one)), std::int32_t(std::lrint(v * one)),
                            out);
        }
    }
}

#include "avx2_spans.h"
#include "avx512_spans.h"

template <int C, PixelFormat F>
void drawTriangle(const TriangleRaster& raster, const Affine& map, bool fixed, const FixedMap& fm,
                  const std::uint8_t* reference, int ref_w, int ref_h, Kernels kernels, const Frame& frame,
                  std::uint32_t& covered)
{
    const int padded_width = ref_w + 2;
    const TriangleRows rows = raster.rows();
    const TriangleRaster::RowWalker walker = raster.walk(rows.y0);
    if (!fixed)
        return clampedRows<C, F>(walker, rows, map, reference, ref_w, ref_h, frame, covered);
#if AAMRT_HAVE_AVX2
    if constexpr (C == 3) {
        if constexpr (F == PixelFormat::Rgb565 || F == PixelFormat::Rgb565Be) {
            if (kernels.avx512)
                return fixedRowsColourAvx512<F>(walker, rows, fm, reference, padded_width, frame, covered);
        }
        if (kernels.avx2)
            return fixedRowsColourAvx2<F>(walker, rows, fm, reference, padded_width, frame, covered);
    }
#endif
#if defined(__SSE2__)
    using SimdSpans = std::conditional_t<C == 3, ColourSpansSse2<F>, GreySpansSse2<F>>;
#elif defined(__ARM_NEON)
    using SimdSpans = std::conditional_t<C == 3, ColourSpansNeon<F>, GreySpansNeon<F>>;
#endif
#if defined(__SSE2__) || defined(__ARM_NEON)
    if (kernels.simd)
        return fixedRows<F>(walker, rows, fm, SimdSpans(reference, padded_width, fm.du, fm.dv), frame, covered);
#endif
    fixedRows<F>(walker, rows, fm, PortableSpans<C, F>{reference, padded_width, fm.du, fm.dv}, frame, covered);
}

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

template <int C, PixelFormat F>
void warpAll(const Model& model, const std::int64_t* placed, const std::uint8_t* far, const std::uint8_t* reference,
             Kernels kernels, const Frame& frame, std::uint32_t& covered)
{
    const auto& s = model.sections();
    for (int t = 0; t < model.triangleCount(); ++t) {
        const std::uint16_t* tri = s.triangles + 3 * t;
        if (far[tri[0]] | far[tri[1]] | far[tri[2]])
            continue;
        const std::int64_t xs[3] = {placed[2 * tri[0]], placed[2 * tri[1]], placed[2 * tri[2]]};
        const std::int64_t ys[3] = {placed[2 * tri[0] + 1], placed[2 * tri[1] + 1], placed[2 * tri[2] + 1]};
        TriangleRaster raster;
        if (!raster.setup(xs, ys, frame.width, frame.height))
            continue;
        // Affine map from output pixels to the reference frame through barycentric coordinates
        // of the snapped output triangle (the same vertices the coverage test uses).
        const double sub = 1.0 / (1 << kSubpixelBits);
        const double x0 = xs[0] * sub, y0 = ys[0] * sub;
        const double e1x = (xs[1] - xs[0]) * sub, e1y = (ys[1] - ys[0]) * sub;
        const double e2x = (xs[2] - xs[0]) * sub, e2y = (ys[2] - ys[0]) * sub;
        const double det = e1x * e2y - e1y * e2x;
        const float* r0 = s.ref_shape + 2 * tri[0];
        const float* r1 = s.ref_shape + 2 * tri[1];
        const float* r2 = s.ref_shape + 2 * tri[2];
        const double du1 = r1[0] - r0[0], du2 = r2[0] - r0[0], dv1 = r1[1] - r0[1], dv2 = r2[1] - r0[1];
        // l1 = (dx*e2y - dy*e2x)/det, l2 = (e1x*dy - e1y*dx)/det; u = r0 + l1*du1 + l2*du2.
        Affine a{};
        a.ux = (e2y * du1 - e1y * du2) / det;
        a.uy = (-e2x * du1 + e1x * du2) / det;
        a.vx = (e2y * dv1 - e1y * dv2) / det;
        a.vy = (-e2x * dv1 + e1x * dv2) / det;
        a.u0 = r0[0] - a.ux * x0 - a.uy * y0;
        a.v0 = r0[1] - a.vx * x0 - a.vy * y0;
        FixedMap fm{};
        const bool fixed = fixedMap(a, r0, r1, r2, model.referenceWidth(), model.referenceHeight(), raster.rows().y0, fm);
        drawTriangle<C, F>(raster, a, fixed, fm, reference, model.referenceWidth(), model.referenceHeight(), kernels,
                           frame, covered);
    }
}

template <int C>
void warpFormat(const Model& model, const std::int64_t* placed, const std::uint8_t* far, const std::uint8_t* reference,
                Kernels kernels, const Frame& frame, Color bg, std::uint32_t& covered)
{
    switch (frame.format) {
    case PixelFormat::Gray8:
        fillBackground<PixelFormat::Gray8>(frame, bg);
        return warpAll<C, PixelFormat::Gray8>(model, placed, far, reference, kernels, frame, covered);
    case PixelFormat::Rgb888:
        fillBackground<PixelFormat::Rgb888>(frame, bg);
        return warpAll<C, PixelFormat::Rgb888>(model, placed, far, reference, kernels, frame, covered);
    case PixelFormat::Rgb565:
        fillBackground<PixelFormat::Rgb565>(frame, bg);
        return warpAll<C, PixelFormat::Rgb565>(model, placed, far, reference, kernels, frame, covered);
    case PixelFormat::Rgb565Be:
        fillBackground<PixelFormat::Rgb565Be>(frame, bg);
        return warpAll<C, PixelFormat::Rgb565Be>(model, placed, far, reference, kernels, frame, covered);
    case PixelFormat::Xrgb8888:
        fillBackground<PixelFormat::Xrgb8888>(frame, bg);
        return warpAll<C, PixelFormat::Xrgb8888>(model, placed, far, reference, kernels, frame, covered);
    }
}

bool finite(float v) { return v - v == 0.0f; }

}  // namespace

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

Pose defaultPose(const Model& model, int width, int height, float margin)
{
    Pose pose;
    if (!model.isLoaded() || width <= 0 || height <= 0)
        return pose;
    const auto& s = model.sections();
    const float inset = 2.0f * margin * float(width < height ? width : height);
    const float sx = (float(width) - inset) / s.box_width, sy = (float(height) - inset) / s.box_height;
    pose.scale = sx < sy ? sx : sy;
    pose.rotation = 0.0f;
    // Pixel centres are integers, so the frame's centre is at ((W - 1) / 2, (H - 1) / 2).
    pose.tx = 0.5f * float(width - 1);
    pose.ty = 0.5f * float(height - 1);
    return pose;
}

std::size_t arenaBytes(const Model& model)
{
    return model.isLoaded() ? layout(model).total : 0;
}

Status Renderer::init(const Model& model, void* arena, std::size_t arena_bytes)
{
    model_ = nullptr;
    if (!model.isLoaded())
        return Status::NotLoaded;
    if (!arena || reinterpret_cast<std::uintptr_t>(arena) % kAlign != 0)
        return Status::BufferMisaligned;
    const ArenaLayout l = layout(model);
    if (arena_bytes < l.total)
        return Status::ArenaTooSmall;
    auto* base = static_cast<std::uint8_t*>(arena);
    std::memset(base, 0, l.total);  // the reference image's unused pixels and border stay 0
    shape_weights_ = reinterpret_cast<std::int32_t*>(base + l.shape_weights);
    texture_weights_ = reinterpret_cast<std::int16_t*>(base + l.texture_weights);
    shape_ = reinterpret_cast<float*>(base + l.shape);
    placed_ = reinterpret_cast<std::int64_t*>(base + l.placed);
    far_ = base + l.far;
    texture_ = reinterpret_cast<std::int16_t*>(base + l.texture);
    reference_ = base + l.reference;
    used_ = l.total;
    model_ = &model;
    texture_fraction_ = textureFraction(model.sections().texture_scale, model.modeCount(), model.textureBasisBits(),
                                        clamp_sd_);
    return texture_fraction_ >= 0 ? Status::Ok : Status::BadContent;
}

void Renderer::setSimd(Simd simd)
{
    simd_ = simd;
    avx2_ = (simd == Simd::Widest || simd == Simd::NoAvx512) && cpuHasAvx2();
    avx512_ = simd == Simd::Widest && avx2_ && cpuHasAvx512();
}

Status Renderer::setClampSd(float limit)
{
    if (!(limit > 0.0f && limit <= kMaxClampSd))
        return Status::BadOption;
    clamp_sd_ = limit;
    if (model_)  // never negative: the loader checked the largest clamp
        texture_fraction_ = textureFraction(model_->sections().texture_scale, model_->modeCount(),
                                            model_->textureBasisBits(), clamp_sd_);
    return Status::Ok;
}

void Renderer::computeWeights(const float* c, int count)
{
    const auto& s = model_->sections();
    const double shape_unit = double(std::int64_t(1) << s.shape_shift);
    const float texture_unit = float(1 << (16 + texture_fraction_)) / (model_->textureBasisBits() == 8 ? 256.0f : 1.0f);
    non_finite_ = 0;
    for (int j = 0; j < model_->modeCount(); ++j) {
        float u = 0.0f;
        if (j < count) {
            if (finite(c[j]))
                u = c[j] / s.mode_sd[j];
            else
                ++non_finite_;
        }
        u = u < -clamp_sd_ ? -clamp_sd_ : (u > clamp_sd_ ? clamp_sd_ : u);
        // The shifts guarantee |w| <= 32767 at the clamp; the clamp here only guards rounding.
        auto toWeight = [](float v) {
            const long r = std::lrint(v);
            return std::int16_t(r < -32767 ? -32767 : (r > 32767 ? 32767 : r));
        };
        const double ws = double(u) * double(s.shape_scale[j]) * shape_unit;  // |ws| < 2^31 by the shift
        shape_weights_[j] = std::int32_t(ws < -2147483647.0 ? -2147483647.0 : (ws > 2147483647.0 ? 2147483647.0 : std::nearbyint(ws)));
        texture_weights_[j] = toWeight(u * s.texture_scale[j] * texture_unit);
    }
}

void Renderer::computeShape()
{
    const auto& s = model_->sections();
    const int length = 2 * model_->pointCount();
    if (model_->shapeBasisBits() == 8)
        shapeKernel(s.shape_mean, static_cast<const std::int8_t*>(s.shape_basis), shape_weights_, model_->modeCount(),
                    length, s.shape_shift, shape_);
    else if (model_->shapeBasisBits() == 16)
        shapeKernel(s.shape_mean, static_cast<const std::int16_t*>(s.shape_basis), shape_weights_, model_->modeCount(),
                    length, s.shape_shift, shape_);
    else
        shapeKernel(s.shape_mean, static_cast<const std::int32_t*>(s.shape_basis), shape_weights_, model_->modeCount(),
                    length, s.shape_shift, shape_);
}

void Renderer::placeShape(const Pose& pose)
{
    const auto& s = model_->sections();
    const float cs = pose.scale * std::cos(pose.rotation), sn = pose.scale * std::sin(pose.rotation);
    const float sub = float(1 << kSubpixelBits);
    for (int i = 0; i < model_->pointCount(); ++i) {
        const float dx = shape_[2 * i] - s.anchor_x, dy = shape_[2 * i + 1] - s.anchor_y;
        // Counter-clockwise on screen with y down: x' = c dx + s dy, y' = -s dx + c dy.
        const float x = cs * dx + sn * dy + pose.tx, y = -sn * dx + cs * dy + pose.ty;
        const bool out = !(x > -kMaxPlacedCoordinate && x < kMaxPlacedCoordinate && y > -kMaxPlacedCoordinate &&
                           y < kMaxPlacedCoordinate);
        far_[i] = out ? 1 : 0;
        placed_[2 * i] = out ? 0 : std::llrint(double(x) * sub);
        placed_[2 * i + 1] = out ? 0 : std::llrint(double(y) * sub);
    }
}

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

Status Renderer::render(const float* c, int count, const Pose& pose, const Frame& frame, Color background)
{
    if (!model_)
        return Status::NotLoaded;
    if ((count > 0 && !c) || count < 0 || count > model_->modeCount())
        return Status::BadParams;
    const int bytes = bytesPerPixel(frame.format);
    if (!frame.pixels || bytes == 0 || frame.width < 1 || frame.height < 1 || frame.width > kMaxFrameSide ||
        frame.height > kMaxFrameSide || frame.stride < frame.width * bytes)
        return Status::BadFrame;
    if (!finite(pose.scale) || !finite(pose.rotation) || !finite(pose.tx) || !finite(pose.ty) ||
        std::fabs(pose.scale) > 1e4f || std::fabs(pose.tx) > 1e6f || std::fabs(pose.ty) > 1e6f)
        return Status::BadPose;
    computeWeights(c, count);
    computeShape();
    placeShape(pose);
    computeTexture();
    fillReference();
    covered_ = 0;
    if (model_->channels() == 1)
        warpFormat<1>(*model_, placed_, far_, reference_, kernelsOf(avx512_, avx2_, simd_), frame, background, covered_);
    else
        warpFormat<3>(*model_, placed_, far_, reference_, kernelsOf(avx512_, avx2_, simd_), frame, background, covered_);
    return Status::Ok;
}

}  // namespace aamrt
