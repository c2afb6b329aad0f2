// Stage 3 of a frame: the piecewise-affine warp. Each triangle of the placed shape is walked row
// by row (TriangleRaster::RowWalker), its spans mapped into the reference image in fixed point
// and sampled bilinearly into the frame. Per-ISA samplers: triangle_walk_sse2.h, _avx2.h,
// _avx512.h, _neon.h; sampleRun here is the portable definition they match.
#include "aamrt/format.h"
#include "aamrt/raster.h"
#include "aamrt/renderer.h"
#include "fixed_point.h"
#include "pixel_formats.h"
#include "render_stages.h"
#include "simd.h"

#include <cmath>
#include <cstring>
#include <type_traits>
#include <utility>

namespace aamrt {

namespace {

using namespace detail;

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

#include "triangle_walk_sse2.h"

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

#include "triangle_walk_neon.h"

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

#include "triangle_walk_avx2.h"
#include "triangle_walk_avx512.h"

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

template <int C, PixelFormat F>
void warpAll(const Model& model, const WarpInput& in, const Frame& frame, std::uint32_t& covered)
{
    const auto& s = model.sections();
    const std::int64_t* placed = in.placed;
    const std::uint8_t* reference = in.reference;
    const Kernels kernels = in.kernels;
    const int count = in.order ? in.order_count : model.triangleCount();
    for (int k = 0; k < count; ++k) {
        const std::uint16_t* tri = s.triangles + 3 * (in.order ? int(in.order[k]) : k);
        if (in.far[tri[0]] | in.far[tri[1]] | in.far[tri[2]])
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
void warpFormat(const Model& model, const WarpInput& in, const Frame& frame, std::uint32_t& covered)
{
    switch (frame.format) {
    case PixelFormat::Gray8: return warpAll<C, PixelFormat::Gray8>(model, in, frame, covered);
    case PixelFormat::Rgb888: return warpAll<C, PixelFormat::Rgb888>(model, in, frame, covered);
    case PixelFormat::Rgb565: return warpAll<C, PixelFormat::Rgb565>(model, in, frame, covered);
    case PixelFormat::Rgb565Be: return warpAll<C, PixelFormat::Rgb565Be>(model, in, frame, covered);
    case PixelFormat::Xrgb8888: return warpAll<C, PixelFormat::Xrgb8888>(model, in, frame, covered);
    }
}

}  // namespace

namespace detail {

void warpFrame(const Model& model, const WarpInput& in, const Frame& frame, Color background, std::uint32_t& covered)
{
    fillBackground(frame, background);
    if (model.channels() == 1)
        warpFormat<1>(model, in, frame, covered);
    else
        warpFormat<3>(model, in, frame, covered);
}

}  // namespace detail

}  // namespace aamrt
