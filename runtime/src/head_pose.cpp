// A frame at a head pose (models with HEAD_3D only): the 2D shape of c, in the reference frame,
// is lifted to 3D by each point's depth (the mean's, plus each mode's share, linear in c like
// the shape), turned from the reference pose to the asked pose about the face's centre, and
// projected by dropping the depth (weak perspective: the 2D pose then places and scales it as
// always). The triangles are then drawn far to near, those that face away left out, so the
// nose is drawn over the cheek behind it. Cost: n*m multiply-adds and a sort of T triangles.
#include "aamrt/format.h"
#include "aamrt/raster.h"
#include "aamrt/renderer.h"

#include <algorithm>
#include <cmath>

namespace aamrt {

namespace {

struct Matrix3 {
    float m[9];  // row-major
    float operator()(int r, int c) const { return m[3 * r + c]; }
};

Matrix3 multiply(const Matrix3& a, const Matrix3& b)
{
    Matrix3 p{};
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c)
            p.m[3 * r + c] = a(r, 0) * b(0, c) + a(r, 1) * b(1, c) + a(r, 2) * b(2, c);
    return p;
}

Matrix3 transposed(const Matrix3& a)
{
    return {{a(0, 0), a(1, 0), a(2, 0), a(0, 1), a(1, 1), a(2, 1), a(0, 2), a(1, 2), a(2, 2)}};
}

// Face frame -> camera, rotation = roll * pitch * yaw (the desktop's pose3d::rotationOf).
Matrix3 rotationOf(const HeadPose& head)
{
    const float cy = std::cos(head.yaw), sy = std::sin(head.yaw);
    const float cp = std::cos(head.pitch), sp = std::sin(head.pitch);
    const float cr = std::cos(head.roll), sr = std::sin(head.roll);
    const Matrix3 yaw{{cy, 0, -sy, 0, 1, 0, sy, 0, cy}};
    const Matrix3 pitch{{1, 0, 0, 0, cp, -sp, 0, sp, cp}};
    const Matrix3 roll{{cr, sr, 0, -sr, cr, 0, 0, 0, 1}};
    return multiply(roll, multiply(pitch, yaw));
}

Matrix3 referenceRotation(const Model& model)
{
    Matrix3 r{};
    for (int k = 0; k < 9; ++k)
        r.m[k] = model.sections().head3d[k];
    return r;
}

// Twice the signed area of a triangle (the sign is its winding).
template <class T>
T signedArea(T x0, T y0, T x1, T y1, T x2, T y2)
{
    return (x1 - x0) * (y2 - y0) - (y1 - y0) * (x2 - x0);
}

}  // namespace

HeadPose referenceHeadPose(const Model& model)
{
    HeadPose head;
    if (!model.hasHead3d())
        return head;
    const Matrix3 r = referenceRotation(model);
    const float sine = r(2, 1) < -1.0f ? -1.0f : (r(2, 1) > 1.0f ? 1.0f : r(2, 1));
    head.pitch = std::asin(sine);
    head.yaw = std::atan2(r(2, 0), r(2, 2));
    head.roll = std::atan2(r(0, 1), r(1, 1));
    return head;
}

Status cAtHead(const Model& model, const float* expression, int m, const HeadPose& head, float* c)
{
    if (!model.hasCByAngles())
        return model.isLoaded() ? Status::NoCByAngles : Status::NotLoaded;
    if (!expression || !c || m != model.modeCount())
        return Status::BadParams;
    for (float angle : {head.yaw, head.pitch, head.roll})
        if (!(std::fabs(angle) <= kMaxHeadAngle))
            return Status::BadPose;
    const HeadPose ref = referenceHeadPose(model);
    const float turn[3] = {head.yaw - ref.yaw, head.pitch - ref.pitch, head.roll - ref.roll};
    const float* slopes = model.sections().c_by_angles;
    for (int j = 0; j < m; ++j)
        c[j] = expression[j] + slopes[3 * j] * turn[0] + slopes[3 * j + 1] * turn[1] + slopes[3 * j + 2] * turn[2];
    return Status::Ok;
}

void Renderer::turnHead(const HeadPose& head, const HeadPose* seen)
{
    const auto& s = model_->sections();
    const int n = model_->pointCount(), m = model_->modeCount();
    const float* depth_mean = s.head3d + format::kHead3dHeaderFloats;
    const float* depth_basis = depth_mean + n;
    const float pivot = s.head3d[9];
    // The camera c's shape is seen from (the reference camera unless told) -> face frame -> the
    // asked camera.
    const Matrix3 from = seen ? rotationOf(*seen) : referenceRotation(*model_);
    const Matrix3 turn = multiply(rotationOf(head), transposed(from));
    for (int i = 0; i < n; ++i) {
        float z = depth_mean[i];
        for (int j = 0; j < m; ++j)
            z += unit_weights_[j] * depth_basis[std::size_t(j) * std::size_t(n) + std::size_t(i)];
        const float x = shape_[2 * i] - s.anchor_x, y = shape_[2 * i + 1] - s.anchor_y;
        z -= pivot;
        shape_[2 * i] = turn(0, 0) * x + turn(0, 1) * y + turn(0, 2) * z + s.anchor_x;
        shape_[2 * i + 1] = turn(1, 0) * x + turn(1, 1) * y + turn(1, 2) * z + s.anchor_y;
        depth_[i] = turn(2, 0) * x + turn(2, 1) * y + turn(2, 2) * z;
    }
}

int Renderer::orderTriangles()
{
    const auto& s = model_->sections();
    int drawn = 0;
    for (int t = 0; t < model_->triangleCount(); ++t) {
        const std::uint16_t* v = s.triangles + 3 * t;
        if (far_[v[0]] | far_[v[1]] | far_[v[2]])
            continue;  // the walk would skip it anyway
        const float* r = s.ref_shape;
        const float reference = signedArea(r[2 * v[0]], r[2 * v[0] + 1], r[2 * v[1]], r[2 * v[1] + 1], r[2 * v[2]],
                                           r[2 * v[2] + 1]);
        const std::int64_t* p = placed_;
        const std::int64_t placed = signedArea(p[2 * v[0]], p[2 * v[0] + 1], p[2 * v[1]], p[2 * v[1] + 1], p[2 * v[2]],
                                               p[2 * v[2] + 1]);
        // A triangle whose winding turned over faces away from the camera.
        if (placed == 0 || (placed > 0) != (reference > 0.0f)) {
            ++culled_;
            continue;
        }
        triangle_depth_[t] = depth_[v[0]] + depth_[v[1]] + depth_[v[2]];
        order_[drawn++] = std::uint16_t(t);
    }
    // Far to near; ties by index, so that every sort gives the same order.
    const float* key = triangle_depth_;
    std::sort(order_, order_ + drawn, [key](std::uint16_t a, std::uint16_t b) {
        return key[a] != key[b] ? key[a] > key[b] : a < b;
    });
    return drawn;
}

}  // namespace aamrt
