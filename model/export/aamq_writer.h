// Serialises already-quantized model content into .aamq bytes (docs/aamq-format.md). Plain
// standard C++ without Eigen or OpenCV, so the runtime's own tests (also in the cross builds)
// can build small synthetic models with it; the exporter (exporter.h) fills it from an AamModel.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace aam::aamq {

struct CopyPixel {  // the writer merges neighbours with consecutive samples into runs
    std::uint16_t x = 0, y = 0;
    std::uint32_t sample = 0;
};

// The writer turns these into BLEND_RUNS (row-consecutive pixels), BLEND_TRIANGLES (the distinct
// sample triples, first seen in raster order) and BLEND_ENTRIES (triangle, w0, w1): w2 is not
// stored, the weights must sum to 32768.
struct BlendPixel {
    std::uint16_t x = 0, y = 0;
    std::array<std::uint32_t, 3> sample{};
    std::array<std::uint16_t, 3> weight{};  // Q15, summing to 32768
};

struct Expression {
    std::string name;  // 1..31 bytes
    std::vector<float> c;
};

struct Content {
    int channels = 1, points = 0, modes = 0, samples = 0;
    int ref_width = 0, ref_height = 0;
    bool subdivided = false;
    int shape_bits = 32, texture_bits = 8, mean_bits = 8;
    int blend_index_bits = 0;  // 16 or 32; 0: 16 when the samples and blend triangles fit u16, else 32
    float anchor_x = 0, anchor_y = 0, box_width = 0, box_height = 0;
    std::vector<float> mode_sd;                          // [m]
    std::vector<std::int32_t> shape_mean;                // [2n], 1/65536 pixel
    std::vector<float> shape_scale;                      // [m]
    std::vector<std::int32_t> shape_basis;               // [m][2n], codes (fitting shape_bits)
    std::vector<std::uint16_t> texture_mean;             // [samples*channels]: 0..255, or Q8 for 16 bits
    std::vector<float> texture_scale;                    // [m]
    std::vector<std::int32_t> texture_basis;             // [m][samples*channels], codes (8 or 16 bits)
    std::vector<std::array<std::uint16_t, 3>> triangles;
    std::vector<float> ref_shape;                        // [2n]
    std::vector<CopyPixel> copy_pixels;
    std::vector<BlendPixel> blend_pixels;
    std::vector<Expression> expressions;
    // HEAD_3D (format.h) when not empty: 16 header floats (rotation, pivot depth, zeros), the
    // mean's depths [n], each mode's depth change at +1 sd [m][n].
    std::vector<float> head3d;
    // C_BY_ANGLES (format.h) when not empty (and HEAD_3D is there): [m][3], c's change per radian
    // of yaw, pitch and roll from the reference pose.
    std::vector<float> c_by_angles;
};

// Throws std::invalid_argument when the content's vectors disagree with its dimensions.
std::vector<std::uint8_t> write(const Content& content);

// Symmetric per-column quantization: column j of `values` (rows x modes, column-major) becomes
// codes with |code| <= 2^(bits-1) - 1 (bits 8, 16 or 32) and scale[j] = max|column| / code_max,
// value ~= scale * code. An all-zero column gets scale 0.
void quantizeColumns(const double* values, int rows, int modes, int bits, std::vector<float>& scales,
                     std::vector<std::int32_t>& codes);

}  // namespace aam::aamq
