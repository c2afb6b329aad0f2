// Stage 1 of a frame: mode weights from c (clamped, NaN as 0), the shape as int64 sums of
// int32 weights over the basis codes, and its placement by the pose in 1/256 pixel.
#include "aamrt/format.h"
#include "aamrt/raster.h"
#include "aamrt/renderer.h"
#include "render_stages.h"

#include <cmath>

namespace aamrt {

namespace {

using detail::finite;

// Placed points further out than this (pixels) are not drawn: it keeps the int64 edge functions
// of the rasterizer far from overflow whatever the pose.
constexpr float kMaxPlacedCoordinate = float(1 << 20);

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

}  // namespace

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
        if (unit_weights_)
            unit_weights_[j] = u;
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

}  // namespace aamrt
