// Triangle rasterisation shared by sampling, the float renderer and coverage masks.
//
// A pixel is covered when its centre (integer coordinates) lies inside the triangle. Vertices
// are snapped to 1/256 pixel and the edge functions are evaluated exactly in 64-bit integers,
// with a top-left style tie rule on edges, so that triangles sharing an edge leave no cracks and
// never both cover a pixel. The device runtime uses the same rule, so the two renders agree
// pixel for pixel on coverage.
#pragma once

#include <cmath>
#include <cstdint>
#include <algorithm>

namespace aam {

constexpr int kSubpixelBits = 8;
constexpr double kSubpixelScale = 1 << kSubpixelBits;

// Whether points exactly on the edge a->b belong to the triangle. Antisymmetric in the edge's
// direction, so the neighbour (which walks the edge b->a) gets exactly the complement.
inline bool edgeOwnsBoundary(std::int64_t dx, std::int64_t dy)
{
    return dy > 0 || (dy == 0 && dx < 0);
}

// Calls f(x, y, w0, w1, w2) for every covered pixel inside [0, width) x [0, height), with the
// barycentric weights of vertices 0, 1, 2 at the pixel centre. Degenerate triangles cover nothing.
template <class F>
void rasterTriangle(double x0, double y0, double x1, double y1, double x2, double y2, int width, int height, F&& f)
{
    if (!(std::isfinite(x0) && std::isfinite(y0) && std::isfinite(x1) && std::isfinite(y1) && std::isfinite(x2) &&
          std::isfinite(y2)))
        return;
    // Far outside any frame there is nothing to draw, and snapping must not overflow.
    const double limit = 1 << 20;
    if (std::max({std::fabs(x0), std::fabs(y0), std::fabs(x1), std::fabs(y1), std::fabs(x2), std::fabs(y2)}) > limit)
        return;
    std::int64_t X[3] = {std::llround(x0 * kSubpixelScale), std::llround(x1 * kSubpixelScale),
                         std::llround(x2 * kSubpixelScale)};
    std::int64_t Y[3] = {std::llround(y0 * kSubpixelScale), std::llround(y1 * kSubpixelScale),
                         std::llround(y2 * kSubpixelScale)};
    auto edge = [&](int a, int b, std::int64_t px, std::int64_t py) {
        return (X[b] - X[a]) * (py - Y[a]) - (Y[b] - Y[a]) * (px - X[a]);
    };
    std::int64_t area = edge(0, 1, X[2], Y[2]);
    if (area == 0)
        return;
    // Make the orientation positive; remember the permutation to report weights per vertex.
    int order[3] = {0, 1, 2};
    if (area < 0) {
        std::swap(order[1], order[2]);
        std::swap(X[1], X[2]);
        std::swap(Y[1], Y[2]);
        area = -area;
    }
    const bool own12 = edgeOwnsBoundary(X[2] - X[1], Y[2] - Y[1]);
    const bool own20 = edgeOwnsBoundary(X[0] - X[2], Y[0] - Y[2]);
    const bool own01 = edgeOwnsBoundary(X[1] - X[0], Y[1] - Y[0]);
    const std::int64_t s = 1 << kSubpixelBits;
    auto floorDiv = [](std::int64_t v, std::int64_t d) { return v >= 0 ? v / d : -((-v + d - 1) / d); };
    auto ceilDiv = [&](std::int64_t v, std::int64_t d) { return -floorDiv(-v, d); };
    int xmin = int(std::max<std::int64_t>(0, ceilDiv(std::min({X[0], X[1], X[2]}), s)));
    int xmax = int(std::min<std::int64_t>(width - 1, floorDiv(std::max({X[0], X[1], X[2]}), s)));
    int ymin = int(std::max<std::int64_t>(0, ceilDiv(std::min({Y[0], Y[1], Y[2]}), s)));
    int ymax = int(std::min<std::int64_t>(height - 1, floorDiv(std::max({Y[0], Y[1], Y[2]}), s)));
    const double inv_area = 1.0 / double(area);
    for (int y = ymin; y <= ymax; ++y) {
        for (int x = xmin; x <= xmax; ++x) {
            std::int64_t px = std::int64_t(x) * s, py = std::int64_t(y) * s;
            std::int64_t e0 = edge(1, 2, px, py);  // weight of vertex 0
            std::int64_t e1 = edge(2, 0, px, py);  // weight of vertex 1
            std::int64_t e2 = edge(0, 1, px, py);  // weight of vertex 2
            if (e0 < 0 || e1 < 0 || e2 < 0)
                continue;
            if ((e0 == 0 && !own12) || (e1 == 0 && !own20) || (e2 == 0 && !own01))
                continue;
            double w[3];
            w[order[0]] = double(e0) * inv_area;
            w[order[1]] = double(e1) * inv_area;
            w[order[2]] = double(e2) * inv_area;
            f(x, y, w[0], w[1], w[2]);
        }
    }
}

}  // namespace aam
