// A validated, read-only view of an .aamq model inside the caller's buffer (no copy is made:
// the buffer must outlive the Model and stay unchanged).
#pragma once

#include "aamrt/status.h"

#include <cstddef>
#include <cstdint>

namespace aamrt {

class Model {
public:
    // Checks everything (header, table, every section's bounds, alignment, size and CRC, every
    // index and weight) before accepting the buffer. `data` must be 16-byte aligned.
    // On failure the model stays unloaded and `diagnostic` (if given) says what is wrong.
    Status load(const void* data, std::size_t size, Diagnostic* diagnostic = nullptr);
    bool isLoaded() const { return loaded_; }

    int channels() const { return channels_; }
    int pointCount() const { return points_; }
    int triangleCount() const { return triangles_; }
    int modeCount() const { return modes_; }
    int sampleCount() const { return samples_; }
    int referenceWidth() const { return ref_width_; }
    int referenceHeight() const { return ref_height_; }
    int shapeBasisBits() const { return shape_bits_; }  // 8, 16 or 32
    int textureBasisBits() const { return texture_bits_; }
    int textureMeanBits() const { return mean_bits_; }
    bool subdivided() const { return subdivided_; }
    std::size_t fileBytes() const { return file_bytes_; }
    float modeSd(int mode) const;
    // Whether the file carries the face's depth (HEAD_3D), so that the renderer can draw the
    // head at a 3D pose (Renderer::render with a HeadPose).
    bool hasHead3d() const { return loaded_ && s_.head3d != nullptr; }
    // Whether it carries c's change with the head's angles (C_BY_ANGLES), so that an expression
    // apart from the pose can be put at a pose (cAtHead, renderer.h).
    bool hasCByAngles() const { return loaded_ && s_.c_by_angles != nullptr; }

    int expressionCount() const { return expressions_; }
    const char* expressionName(int index) const;  // nullptr when out of range
    // Copies the expression's c (modeCount() values) to `c`; false when out of range.
    bool expressionParams(int index, float* c) const;
    int findExpression(const char* name) const;  // -1 when absent

    // Raw section access for the renderer (valid after a successful load).
    struct Sections {
        const float* mode_sd;
        const std::int32_t* shape_mean;
        const float* shape_scale;
        const void* shape_basis;
        const void* texture_mean;
        const float* texture_scale;
        const void* texture_basis;
        const std::uint16_t* triangles;
        const float* ref_shape;
        const std::uint8_t* copy_pixels;
        const std::uint8_t* blend_runs;
        const std::uint8_t* blend_triangles;
        const std::uint8_t* blend_entries;
        const std::uint8_t* expressions;
        const float* head3d;  // HEAD_3D (format.h), or null when the file has none
        const float* c_by_angles;  // C_BY_ANGLES (format.h), or null when the file has none
        std::uint32_t copy_count;  // copy runs
        std::uint32_t blend_run_count, blend_triangle_count, blend_entry_count;
        int blend_index_bits;  // 16 or 32
        std::uint32_t texture_length;  // padded to whole blocks
        float anchor_x, anchor_y, box_width, box_height;
        // Fixed-point fraction bits of the shape's per-frame mode weights, derived at load from
        // the scales so that no accumulator can overflow (docs/aamq-format.md, "Arithmetic").
        // The texture's depend on the clamp too: the renderer derives them.
        int shape_shift;
    };
    const Sections& sections() const { return s_; }

private:
    bool loaded_ = false;
    int channels_ = 0, points_ = 0, triangles_ = 0, modes_ = 0, samples_ = 0;
    int ref_width_ = 0, ref_height_ = 0;
    int shape_bits_ = 0, texture_bits_ = 0, mean_bits_ = 0, expressions_ = 0;
    bool subdivided_ = false;
    std::size_t file_bytes_ = 0;
    Sections s_{};
};

}  // namespace aamrt
