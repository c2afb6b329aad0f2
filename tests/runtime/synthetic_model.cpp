#include "synthetic_model.h"

#include "aamrt/renderer.h"

#include "aamrt/format.h"

#include <cmath>
#include <cstdio>
#include <random>

namespace aamtest {

aam::aamq::Content syntheticContent(int channels, bool blend, int side)
{
    aam::aamq::Content c;
    c.channels = channels;
    c.points = 5;
    c.modes = 2;
    c.ref_width = side;
    c.ref_height = side;
    c.subdivided = blend;
    const float hi = float(side - 1);
    c.ref_shape = {0, 0, hi, 0, hi, hi, 0, hi, hi / 2, hi / 2};
    for (float v : c.ref_shape)
        c.shape_mean.push_back(std::int32_t(v * 65536));
    c.triangles = {{0, 1, 4}, {1, 2, 4}, {2, 3, 4}, {3, 0, 4}};
    c.anchor_x = hi / 2, c.anchor_y = hi / 2, c.box_width = hi, c.box_height = hi;
    c.mode_sd = {1.5f, 1.5f};
    // Shape mode 0: centre point +2, +1 pixels per sd; codes 2 and 1 at scale 1 (16-bit).
    c.shape_scale = {1.0f, 1.0f};
    c.shape_basis.assign(2 * 10, 0);
    c.shape_basis[8] = 2, c.shape_basis[9] = 1;
    c.samples = side * side;
    const int length = c.samples * channels;
    c.texture_scale = {1.0f, 10.0f / 127.0f};
    c.texture_basis.assign(std::size_t(2) * length, 0);
    for (int y = 0; y < side; ++y)
        for (int x = 0; x < side; ++x) {
            const int s = y * side + x;
            const int values[3] = {40 + 8 * x, 200 - 8 * y, 100};
            for (int k = 0; k < channels; ++k) {
                c.texture_mean.push_back(std::uint16_t(values[k] < 0 ? 0 : (values[k] > 255 ? 255 : values[k])));
                c.texture_basis[std::size_t(length) + s * channels + k] = 127;  // mode 1
            }
            if (!blend) {
                c.copy_pixels.push_back({std::uint16_t(x), std::uint16_t(y), std::uint32_t(s)});
            } else {
                const std::uint32_t other = std::uint32_t(y * side + (x + 1) % side);
                c.blend_pixels.push_back({std::uint16_t(x), std::uint16_t(y), {std::uint32_t(s), other, 0}, {8192, 24576, 0}});
            }
        }
    c.expressions = {{"smile", {1.5f, 0.0f}}, {"bright", {0.0f, 3.0f}}};
    return c;
}

void addSyntheticHead(aam::aamq::Content& c, float nose, float reference_yaw)
{
    const float cy = std::cos(reference_yaw), sy = std::sin(reference_yaw);
    // Face frame -> reference camera: the yaw matrix of docs/pose3d.md, row-major.
    c.head3d = {cy, 0, -sy, 0, 1, 0, sy, 0, cy};
    const float depths[5] = {0, 0, 0, 0, -nose};
    c.head3d.push_back(-nose / 5);  // pivot: the mean depth
    c.head3d.resize(aamrt::format::kHead3dHeaderFloats, 0.0f);
    c.head3d.insert(c.head3d.end(), depths, depths + 5);
    const float mode0[5] = {0, 0, 0, 0, -1.5f}, mode1[5] = {};  // per +1 sd (sd 1.5)
    c.head3d.insert(c.head3d.end(), mode0, mode0 + 5);
    c.head3d.insert(c.head3d.end(), mode1, mode1 + 5);
}

std::vector<std::uint8_t> readFile(const char* path)
{
    std::vector<std::uint8_t> bytes;
    if (FILE* f = std::fopen(path, "rb")) {
        std::uint8_t buffer[65536];
        std::size_t got;
        while ((got = std::fread(buffer, 1, sizeof buffer, f)) > 0)
            bytes.insert(bytes.end(), buffer, buffer + got);
        std::fclose(f);
    }
    return bytes;
}

int simdPathMismatches(const aamrt::Model& model, aamrt::Renderer::Simd widest, aamrt::Renderer::Simd other, int* frames)
{
    using namespace aamrt;
    AlignedBytes arena_wide(std::vector<std::uint8_t>(arenaBytes(model))), arena_narrow(std::vector<std::uint8_t>(arenaBytes(model)));
    Renderer wide, narrow;
    if (wide.init(model, arena_wide.data.get(), arena_wide.size) != Status::Ok ||
        narrow.init(model, arena_narrow.data.get(), arena_narrow.size) != Status::Ok)
        return -1;
    wide.setSimd(widest);
    narrow.setSimd(other);
    const int m = model.modeCount();
    std::vector<std::vector<float>> cs(1, std::vector<float>(std::size_t(m), 0.0f));
    for (int j = 0; j < m; ++j)
        for (float sd : {-3.0f, 3.0f}) {
            std::vector<float> c(std::size_t(m), 0.0f);
            c[std::size_t(j)] = sd * model.modeSd(j);
            cs.push_back(c);
        }
    std::mt19937 rng(11);
    std::normal_distribution<float> normal(0.0f, 2.0f);
    for (int k = 0; k < 4; ++k) {
        std::vector<float> c(static_cast<std::size_t>(m));
        for (int j = 0; j < m; ++j)
            c[std::size_t(j)] = normal(rng) * model.modeSd(j);
        cs.push_back(c);
    }
    int mismatches = 0, count = 0;
    for (auto [w, h] : {std::pair{240, 240}, std::pair{97, 61}}) {
        const Pose base = defaultPose(model, w, h);
        const Pose poses[] = {base,
                              {base.scale * 0.8f, 0.3f, base.tx + 3.3f, base.ty - 1.7f},
                              {base.scale * 1.3f, -2.0f, base.tx + 0.6f * float(w), base.ty},
                              {-base.scale, 0.0f, base.tx, base.ty}};
        for (PixelFormat f : {PixelFormat::Gray8, PixelFormat::Rgb888, PixelFormat::Rgb565, PixelFormat::Rgb565Be,
                              PixelFormat::Xrgb8888}) {
            const int stride = w * bytesPerPixel(f) + 5;  // padded rows: nothing may be written there
            std::vector<std::uint8_t> a(std::size_t(stride) * h, 0xA5), b(a);
            const Frame fa{a.data(), w, h, stride, f}, fb{b.data(), w, h, stride, f};
            for (const Pose& pose : poses)
                for (const auto& c : cs) {
                    wide.render(c.data(), m, pose, fa, {10, 200, 30});
                    narrow.render(c.data(), m, pose, fb, {10, 200, 30});
                    ++count;
                    mismatches += a != b ? 1 : 0;
                }
        }
    }
    if (frames)
        *frames = count;
    return mismatches;
}

}  // namespace aamtest
