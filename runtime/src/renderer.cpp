// The per-frame path: mode weights -> shape and texture (integer dot products) -> reference
// image -> piecewise-affine warp into the frame. Everything lives in the arena carved by init().
// The stages are in files of their own (render_stages.h lists them); this file carves the arena
// and runs them.
#include "aamrt/renderer.h"

#include "aamrt/format.h"
#include "aamrt/raster.h"
#include "fixed_point.h"
#include "render_stages.h"
#include "simd.h"

#include <cmath>
#include <cstring>

namespace aamrt {

namespace {

using namespace detail;

constexpr std::size_t kAlign = 16;
constexpr int kMaxFrameSide = 8192;

bool validHead(const HeadPose& head)
{
    return std::fabs(head.yaw) <= kMaxHeadAngle && std::fabs(head.pitch) <= kMaxHeadAngle &&
           std::fabs(head.roll) <= kMaxHeadAngle;  // also false for NaN
}

bool validLight(const Light& light)
{
    for (int ch = 0; ch < 3; ++ch)
        if (!(light.gain[ch] >= 1.0f / kMaxLightGain && light.gain[ch] <= kMaxLightGain &&
              std::fabs(light.offset[ch]) <= kMaxLightOffset))
            return false;
    return true;
}

std::size_t alignUp(std::size_t v) { return (v + kAlign - 1) / kAlign * kAlign; }

struct ArenaLayout {
    std::size_t shape_weights, texture_weights, shape, placed, far, texture, reference, total;
    std::size_t unit_weights, depth, triangle_depth, order;  // with HEAD_3D only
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
    if (model.hasHead3d()) {
        const std::size_t t = std::size_t(model.triangleCount());
        l.unit_weights = take(4 * m);
        l.depth = take(4 * n);
        l.triangle_depth = take(4 * t);
        l.order = take(2 * t);
    }
    l.total = at;
    return l;
}

}  // namespace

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
    const bool head = model.hasHead3d();
    unit_weights_ = head ? reinterpret_cast<float*>(base + l.unit_weights) : nullptr;
    depth_ = head ? reinterpret_cast<float*>(base + l.depth) : nullptr;
    triangle_depth_ = head ? reinterpret_cast<float*>(base + l.triangle_depth) : nullptr;
    order_ = head ? reinterpret_cast<std::uint16_t*>(base + l.order) : nullptr;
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

Status Renderer::render(const float* c, int count, const Pose& pose, const Frame& frame, Color background)
{
    return render(c, count, pose, frame, background, nullptr);
}

Status Renderer::render(const float* c, int count, const Pose& pose, const Frame& frame, Color background,
                        const Light* light)
{
    return render(c, count, pose, frame, background, light, nullptr);
}

Status Renderer::render(const float* c, int count, const Pose& pose, const Frame& frame, Color background,
                        const Light* light, const HeadPose* head)
{
    return draw(c, count, pose, frame, background, light, head, nullptr);
}

Status Renderer::render(const float* c, int count, const Pose& pose, const Frame& frame, Color background,
                        const Light* light, const HeadPose& head, const HeadPose& seen)
{
    return draw(c, count, pose, frame, background, light, &head, &seen);
}

Status Renderer::draw(const float* c, int count, const Pose& pose, const Frame& frame, Color background,
                      const Light* light, const HeadPose* head, const HeadPose* seen)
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
    if (light && !validLight(*light))
        return Status::BadParams;
    if (head && !model_->hasHead3d())
        return Status::NoHead3d;
    if ((head && !validHead(*head)) || (seen && !validHead(*seen)))
        return Status::BadPose;
    computeWeights(c, count);
    computeShape();
    if (head)
        turnHead(*head, seen);
    placeShape(pose);
    culled_ = 0;
    const int drawn = head ? orderTriangles() : 0;
    computeTexture();
    if (light)
        applyLight(*light);
    fillReference();
    covered_ = 0;
    const WarpInput warp{placed_, far_, reference_, kernelsOf(avx512_, avx2_, simd_), head ? order_ : nullptr, drawn};
    warpFrame(*model_, warp, frame, background, covered_);
    return Status::Ok;
}

bool Renderer::placedPoint(int i, float* x, float* y) const
{
    if (!model_ || i < 0 || i >= model_->pointCount() || far_[i] || !x || !y)
        return false;
    const float unit = 1.0f / float(1 << kSubpixelBits);
    *x = float(placed_[2 * i]) * unit;
    *y = float(placed_[2 * i + 1]) * unit;
    return true;
}

}  // namespace aamrt
