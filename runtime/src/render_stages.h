// What the renderer's stages share (runtime/src, not installed). A frame goes through four
// stages, each in a file of its own with its per-ISA kernels beside it:
//   shape_from_c.cpp     mode weights from c, the shape (integer dot products), its placement
//   head_pose.cpp        (a head pose only) the shape lifted to 3D and turned, triangles ordered
//   texture_from_c.cpp   the texture (multiply-high accumulation) and the reference image
//   triangle_walk.cpp    the piecewise-affine warp: triangle rows, spans and bilinear samplers
//   pixel_formats.cpp    the frame formats (pixel_formats.h: how a pixel is stored)
// renderer.cpp carves the arena and runs them in order (Renderer::render).
#pragma once

#include "aamrt/model.h"
#include "aamrt/renderer.h"

#include <cstdint>

namespace aamrt::detail {

// Which hand-written kernels a render uses (Renderer::setSimd): the AVX-512 and AVX2 forms
// (x86-64 CPUs that have them), the SSE2 / NEON forms, or none (the portable code, which
// defines the integers). AVX-512 implies AVX2.
struct Kernels {
    bool avx512 = false, avx2 = false, simd = true;
};

inline Kernels kernelsOf(bool avx512, bool avx2, Renderer::Simd simd) { return {avx512, avx2, simd != Renderer::Simd::None}; }

// Bytes a reference-image pixel takes: grey 1; colour 4 (R, G, B, 0) so one 32-bit load
// fetches a pixel for the bilinear sample. The texture stage writes this layout (with a
// one-pixel zero border) and the triangle walk samples it.
template <int C>
constexpr int kRefBytes = C == 1 ? 1 : 4;

// False for NaN and the infinities, without <cmath>'s classification (-ffast-math safe).
inline bool finite(float v) { return v - v == 0.0f; }

// What the warp draws: the placed shape (1/256 pixel; `far` marks points too far out to draw),
// the reference image (channels of the model, the texture stage's layout) and the kernels;
// every triangle in the mesh's order when `order` is null, else the `order_count` triangles it
// names, in that order (a turned head: far to near).
struct WarpInput {
    const std::int64_t* placed = nullptr;
    const std::uint8_t* far = nullptr;
    const std::uint8_t* reference = nullptr;
    Kernels kernels;
    const std::uint16_t* order = nullptr;
    int order_count = 0;
};

// The frame in `background`, then the triangles warped from the reference image; counts the
// pixels drawn in `covered`.
void warpFrame(const Model& model, const WarpInput& in, const Frame& frame, Color background, std::uint32_t& covered);

// Every pixel of the frame in one colour.
void fillBackground(const Frame& frame, Color background);

}  // namespace aamrt::detail
