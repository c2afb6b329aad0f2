// Exact triangle coverage. Each edge is an integer linear function E(X, Y) of the pixel centre;
// per row the first/last covered column of every edge is kept as a floor quotient that is
// stepped from row to row with one addition and one compare (no division per row).
#include "aamrt/raster.h"

namespace aamrt {

namespace {

// floor(n / d) for d > 0.
std::int64_t floorDiv(std::int64_t n, std::int64_t d)
{
    std::int64_t q = n / d;
    return (n % d != 0 && n < 0) ? q - 1 : q;
}

std::int64_t ceilSubpixelToPixel(std::int64_t v)  // smallest pixel X with X * 256 >= v
{
    return -floorDiv(-v, std::int64_t(1) << kSubpixelBits);
}

}  // namespace

bool TriangleRaster::setup(const std::int64_t* x, const std::int64_t* y, int width, int height)
{
    std::int64_t area = (x[1] - x[0]) * (y[2] - y[0]) - (y[1] - y[0]) * (x[2] - x[0]);
    if (area == 0)
        return false;
    int order[3] = {0, 1, 2};
    if (area < 0) {  // make every edge function positive inside
        order[1] = 2;
        order[2] = 1;
    }
    std::int64_t ymin = y[0], ymax = y[0];
    for (int k = 0; k < 3; ++k) {
        const int i = order[k], j = order[(k + 1) % 3];
        Edge& e = edges_[k];
        e.a = -(y[j] - y[i]);
        e.b = x[j] - x[i];
        e.c = -(e.a * x[i] + e.b * y[i]);
        // Tie rule, the float renderer's (model/triangle_raster.h): a pixel centre exactly on the edge
        // i->j belongs to this triangle when dy > 0, or dy == 0 and dx < 0. With positive
        // orientation and y down those are the bottom and right edges. The rule is antisymmetric
        // in the edge's direction, so the neighbour across the edge gets exactly the complement.
        const std::int64_t dx = x[j] - x[i], dy = y[j] - y[i];
        const bool owns_boundary = dy > 0 || (dy == 0 && dx < 0);
        if (!owns_boundary)
            e.c -= 1;  // E > 0  <=>  E - 1 >= 0 on integers
        ymin = y[k] < ymin ? y[k] : ymin;
        ymax = y[k] > ymax ? y[k] : ymax;
    }
    std::int64_t row0 = ceilSubpixelToPixel(ymin), row1 = floorDiv(ymax, 1 << kSubpixelBits) + 1;
    row0 = row0 < 0 ? 0 : row0;
    row1 = row1 > height ? height : row1;
    rows_ = {int(row0), int(row1 > row0 ? row1 : row0)};
    width_ = width;
    return rows_.y1 > rows_.y0;
}

// Condition per edge: a*256*X + (b*256*Y + c) >= 0.
Span TriangleRaster::span(int row) const
{
    std::int64_t lo = 0, hi = width_;  // [lo, hi)
    for (const Edge& e : edges_) {
        const std::int64_t k = e.a << kSubpixelBits;
        const std::int64_t r = (e.b << kSubpixelBits) * row + e.c;
        if (k > 0) {
            const std::int64_t first = -floorDiv(r, k);  // ceil(-r / k)
            lo = first > lo ? first : lo;
        } else if (k < 0) {
            const std::int64_t last = floorDiv(r, -k);
            hi = last + 1 < hi ? last + 1 : hi;
        } else if (r < 0) {
            return {0, 0};
        }
    }
    return lo < hi ? Span{int(lo), int(hi)} : Span{0, 0};
}

TriangleRaster::RowWalker TriangleRaster::walk(int row) const
{
    constexpr std::int64_t kNever = std::int64_t(1) << 62;
    RowWalker w;
    w.width_ = width_;
    w.row_ = row;
    w.first_row_ = -(std::int64_t(1) << 40);
    w.end_row_ = std::int64_t(1) << 40;
    w.left_[0].q = w.left_[1].q = kNever;  // -q never exceeds 0
    w.right_[0].q = w.right_[1].q = kNever;
    int lefts = 0, rights = 0;
    for (const Edge& e : edges_) {
        const std::int64_t k = e.a << kSubpixelBits;
        const std::int64_t r = (e.b << kSubpixelBits) * row + e.c, d = e.b << kSubpixelBits;
        if (k == 0) {
            // Horizontal: E = r + d * t >= 0 for row + t; d != 0 because the triangle has area.
            if (d > 0)
                w.first_row_ = row - floorDiv(r, d);  // t >= ceil(-r / d)
            else
                w.end_row_ = row + floorDiv(r, -d) + 1;  // t <= floor(r / -d)
            continue;
        }
        // The edges' a sum to zero, so at most two have either sign.
        RowWalker::EdgeStep& s = k > 0 ? w.left_[lefts++ & 1] : w.right_[rights++ & 1];
        s.den = k > 0 ? k : -k;
        s.q = floorDiv(r, s.den);
        s.rem = r - s.q * s.den;
        const std::int64_t dq = floorDiv(d, s.den);
        s.dq_plus_one = dq + 1;
        s.dr_minus_den = d - dq * s.den - s.den;
    }
    w.lefts_ = lefts, w.rights_ = rights;
    return w;
}

}  // namespace aamrt
