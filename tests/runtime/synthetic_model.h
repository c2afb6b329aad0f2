// Small hand-built .aamq models for the runtime tests: a square face of 5 points and 4 triangles
// with a known texture, so expected pixels can be computed by hand. Real models (exported from
// the bundled Cootes photos) are tested in test_fixture.cpp and test_conformance.cpp.
#pragma once

#include "aamq_writer.h"
#include "aamrt/model.h"
#include "aamrt/renderer.h"

#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <vector>

namespace aamtest {

// side x side reference frame; points: 4 corners and the centre, 4 triangles around the centre.
// Texture at pixel (x, y): mean = 40 + 8x (channel 0), 200 - 8y (channel 1), 100 (channel 2).
// Mode 0 moves the centre point by (+2, +1) pixels per sd; mode 1 brightens every value by 10
// grey levels per sd. Both sd 1.5. Colour when channels == 3; subdivided when `blend` is set
// (every pixel then averages two samples with weights 1/4 and 3/4).
aam::aamq::Content syntheticContent(int channels, bool blend = false, int side = 16);

// Gives the synthetic square face a depth (HEAD_3D): the centre point `nose` pixels nearer the
// camera than the corners (a low pyramid), mode 0 bringing it a further pixel nearer per sd;
// the reference pose turned by `reference_yaw` radians (0: straight at the camera).
void addSyntheticHead(aam::aamq::Content& content, float nose = 4.0f, float reference_yaw = 0.0f);

// 16-byte-aligned copy of a byte vector (the runtime requires aligned buffers).
struct AlignedBytes {
    explicit AlignedBytes(const std::vector<std::uint8_t>& bytes) : size(bytes.size())
    {
        data.reset(static_cast<std::uint8_t*>(std::aligned_alloc(16, (size + 15) / 16 * 16 + 16)));
        if (size)
            std::memcpy(data.get(), bytes.data(), size);
    }
    struct Free {
        void operator()(std::uint8_t* p) const { std::free(p); }
    };
    std::unique_ptr<std::uint8_t, Free> data;
    std::size_t size;
};

// Renders `model` with two kernel choices (Renderer::setSimd) for every pixel format, a set of
// poses (default, rotated and scaled, partly off the frame, mirrored) and c vectors (mean,
// +-3 sd per mode, random values past the clamp), at two frame sizes with padded strides;
// returns how many of those frames differ in any byte (0 when the paths agree) and counts the
// frames in `frames`. (Without AVX2, Widest and NoAvx2 are the same path.)
int simdPathMismatches(const aamrt::Model& model, aamrt::Renderer::Simd a, aamrt::Renderer::Simd b, int* frames);

// Reads a whole file; empty when missing.
std::vector<std::uint8_t> readFile(const char* path);

}  // namespace aamtest
