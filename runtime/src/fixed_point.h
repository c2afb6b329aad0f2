// Fixed-point rules shared by the loader (which derives the shifts) and the renderer.
#pragma once

#include <cstdint>

namespace aamrt {

// The largest |c| in sd units the renderer accepts (Renderer::setClampSd). The shifts below are
// chosen so that even at this limit no weight and no accumulator can overflow.
inline constexpr float kMaxClampSd = 6.0f;
inline constexpr int kMaxShapeShift = 60;

// The shape is small (2n values) and decides which pixels the mesh covers, so it is computed
// with int32 weights and int64 accumulators: x_i = mean_i * 2^(F-16) + sum_j code_ij * w_j, in
// units of 2^-F pixel, w_j = round(u_j * scale_j * 2^F). F is the largest in [16, 60] with
//   (a) kMaxClampSd * scale_j * 2^F <= 2^31 - 1 for every j, and
//   (b) (max|mean| + sum_j max|code| * kMaxClampSd * scale_j) * 2^F < 2^62;
// -1 when none (absurd scales). The mean is stored in 1/65536 pixel, hence F >= 16.
inline int shapeShift(const float* scales, int modes, int basis_bits, double mean_max)
{
    const double code_max = basis_bits == 8 ? 127.0 : basis_bits == 16 ? 32767.0 : 2147483647.0;
    double scale_max = 0, total = mean_max + 1.0;
    for (int j = 0; j < modes; ++j) {
        const double s = double(scales[j]) * kMaxClampSd;
        scale_max = s > scale_max ? s : scale_max;
        total += code_max * s;
    }
    for (int shift = kMaxShapeShift; shift >= 16; --shift) {
        const double unit = double(std::int64_t(1) << shift);
        if (scale_max * unit <= 2147483647.0 && total * unit < 4611686018427387904.0)  // 2^62
            return shift;
    }
    return -1;
}

// The texture is accumulated in int16 (twice the SIMD lanes of int32, and a multiply-high per
// term, which SSE2 and NEON both have): value = mean * 2^G + sum_j (c16_ij * w_j) >> 16, with
// c16 the code as int16 (8-bit codes shifted left by 8), w_j = round(u_j * scale16_j * 2^(16+G)),
// and G fraction bits of a grey level. For a clamp of `limit` sd, G is the largest in [0, 6] with
//   (a) limit * scale16_j * 2^(16+G) <= 32767 for every j (w fits int16), and
//   (b) 2^G * (256 + sum_j 32767 * limit * scale16_j) + modes + 1 <= 32767 (no int16 overflow),
// so no sum can wrap for |u| <= limit. -1 when even G = 0 fails (absurd scales).
inline constexpr int kMaxTextureFraction = 6;
inline int textureFraction(const float* scales, int modes, int basis_bits, float limit)
{
    const double to16 = basis_bits == 8 ? 1.0 / 256.0 : 1.0;
    double scale_max = 0, total = 0;
    for (int j = 0; j < modes; ++j) {
        const double s = double(scales[j]) * to16 * limit;
        scale_max = s > scale_max ? s : scale_max;
        total += 32767.0 * s;
    }
    for (int g = kMaxTextureFraction; g >= 0; --g)
        if (scale_max * double(1 << (16 + g)) <= 32767.0 && double(1 << g) * (256.0 + total) + modes + 1 <= 32767.0)
            return g;
    return -1;
}

}  // namespace aamrt
