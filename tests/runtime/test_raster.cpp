// Coverage of meshes by the exact rasterizer: every pixel centre inside the mesh is drawn exactly
// once, none outside, including vertices and edges exactly on pixel centres.
#include "aamrt/raster.h"

#include <catch2/catch.hpp>

#include <cstdint>
#include <random>
#include <vector>

using namespace aamrt;

namespace {

struct Mesh {
    std::vector<std::int64_t> x, y;  // 1/256 pixel
    std::vector<std::array<int, 3>> triangles;
};

// A grid of cols x rows cells, each split in two triangles, vertices jittered by up to `jitter`
// subpixels (0: vertices exactly on pixel centres, edges through many centres).
Mesh grid(int cols, int rows, int cell, int jitter, std::uint32_t seed)
{
    std::mt19937 rng(seed);
    std::uniform_int_distribution<int> d(-jitter, jitter);
    Mesh m;
    for (int r = 0; r <= rows; ++r)
        for (int c = 0; c <= cols; ++c) {
            const bool border = r == 0 || c == 0 || r == rows || c == cols;
            m.x.push_back(std::int64_t(c * cell) * 256 + 512 + (border ? 0 : d(rng)));
            m.y.push_back(std::int64_t(r * cell) * 256 + 512 + (border ? 0 : d(rng)));
        }
    for (int r = 0; r < rows; ++r)
        for (int c = 0; c < cols; ++c) {
            const int a = r * (cols + 1) + c, b = a + 1, e = a + cols + 1, f = e + 1;
            if ((r + c) % 2)
                m.triangles.push_back({a, b, f}), m.triangles.push_back({a, f, e});
            else
                m.triangles.push_back({a, b, e}), m.triangles.push_back({b, f, e});
        }
    return m;
}

std::vector<int> coverage(const Mesh& m, int width, int height)
{
    std::vector<int> count(std::size_t(width) * height, 0);
    for (const auto& t : m.triangles) {
        const std::int64_t xs[3] = {m.x[t[0]], m.x[t[1]], m.x[t[2]]};
        const std::int64_t ys[3] = {m.y[t[0]], m.y[t[1]], m.y[t[2]]};
        TriangleRaster r;
        if (!r.setup(xs, ys, width, height))
            continue;
        for (int y = r.rows().y0; y < r.rows().y1; ++y) {
            const Span s = r.span(y);
            for (int x = s.x0; x < s.x1; ++x)
                ++count[std::size_t(y) * width + x];
        }
    }
    return count;
}

}  // namespace

TEST_CASE("meshes are covered exactly once inside and never outside", "[runtime][raster]")
{
    const int width = 64, height = 64;
    for (int jitter : {0, 100, 300}) {
        for (std::uint32_t seed = 1; seed <= 20; ++seed) {
            const int cell = 4 + int(seed % 5);
            const Mesh m = grid(48 / cell, 48 / cell, cell, jitter, seed);
            const auto count = coverage(m, width, height);
            // The mesh is the axis-aligned box from (2, 2) to (2 + cell*cols, 2 + cell*rows).
            const int x1 = 2 + cell * (48 / cell), y1 = 2 + cell * (48 / cell);
            for (int y = 0; y < height; ++y)
                for (int x = 0; x < width; ++x) {
                    const bool interior = x > 2 && x < x1 && y > 2 && y < y1;
                    const bool outside = x < 2 || x > x1 || y < 2 || y > y1;
                    const int n = count[std::size_t(y) * width + x];
                    INFO("jitter " << jitter << " seed " << seed << " pixel " << x << "," << y);
                    if (interior)
                        REQUIRE(n == 1);
                    else if (outside)
                        REQUIRE(n == 0);
                    else
                        REQUIRE(n <= 1);  // on the outer boundary: bottom and right edges only
                }
        }
    }
}

TEST_CASE("a fan of thin triangles around one point leaves no crack and no overlap", "[runtime][raster]")
{
    // 64 triangles sharing the centre (exactly on a pixel centre) and a 64-gon's corners.
    Mesh m;
    const double cx = 40, cy = 40, radius = 30;
    m.x.push_back(std::int64_t(cx * 256));
    m.y.push_back(std::int64_t(cy * 256));
    const int sides = 64;
    for (int i = 0; i < sides; ++i) {
        const double a = 2 * 3.14159265358979 * i / sides;
        m.x.push_back(std::llround((cx + radius * std::cos(a)) * 256));
        m.y.push_back(std::llround((cy + radius * std::sin(a)) * 256));
    }
    for (int i = 0; i < sides; ++i)
        m.triangles.push_back({0, 1 + i, 1 + (i + 1) % sides});
    const auto count = coverage(m, 80, 80);
    int drawn = 0;
    for (int y = 0; y < 80; ++y)
        for (int x = 0; x < 80; ++x) {
            const int n = count[std::size_t(y) * 80 + x];
            REQUIRE(n <= 1);
            drawn += n;
            const double r = std::hypot(x - cx, y - cy);
            if (r < radius * std::cos(3.14159265358979 / sides) - 0.01)
                REQUIRE(n == 1);
            if (r > radius + 0.01)
                REQUIRE(n == 0);
        }
    CHECK(std::abs(drawn - 3.14159265358979 * radius * radius) < 2 * 3.14159265358979 * radius);
}

TEST_CASE("degenerate and clipped triangles", "[runtime][raster]")
{
    TriangleRaster r;
    const std::int64_t line_x[3] = {0, 256 * 10, 256 * 20}, line_y[3] = {0, 256 * 10, 256 * 20};
    CHECK_FALSE(r.setup(line_x, line_y, 32, 32));
    // A triangle far off screen on every side is clipped to nothing.
    const std::int64_t off_x[3] = {-256 * 100, -256 * 50, -256 * 80}, off_y[3] = {256 * 5, 256 * 5, 256 * 30};
    if (r.setup(off_x, off_y, 32, 32))
        for (int y = r.rows().y0; y < r.rows().y1; ++y)
            CHECK(r.span(y).x0 >= r.span(y).x1);
    // A huge triangle covering the frame covers every pixel, in either winding.
    const std::int64_t big_x[3] = {-256 * 1000, 256 * 1000, 0}, big_y[3] = {-256 * 1000, -256 * 1000, 256 * 1000};
    for (int winding = 0; winding < 2; ++winding) {
        std::int64_t x[3] = {big_x[0], big_x[1], big_x[2]}, y[3] = {big_y[0], big_y[1], big_y[2]};
        if (winding)
            std::swap(x[1], x[2]), std::swap(y[1], y[2]);
        REQUIRE(r.setup(x, y, 32, 24));
        CHECK(r.rows().y0 == 0);
        CHECK(r.rows().y1 == 24);
        for (int row = 0; row < 24; ++row) {
            CHECK(r.span(row).x0 == 0);
            CHECK(r.span(row).x1 == 32);
        }
    }
}

// The renderer walks rows with RowWalker (stepped quotients, horizontal edges as row ranges),
// a batch of rows at a time with fill(); both must give exactly span(row), the direct
// definition, on every row.
TEST_CASE("the row walker gives exactly the spans of the direct edge test", "[runtime][raster]")
{
    std::mt19937 rng(7);
    std::vector<std::array<std::int64_t, 6>> triangles;  // x0 y0 x1 y1 x2 y2 in 1/256 pixel
    for (int jitter : {0, 40, 200}) {
        const Mesh m = grid(9, 7, 13, jitter, std::uint32_t(jitter + 1));
        for (const auto& t : m.triangles)
            triangles.push_back({m.x[t[0]], m.y[t[0]], m.x[t[1]], m.y[t[1]], m.x[t[2]], m.y[t[2]]});
    }
    // Random triangles of every size, partly off the frame, some with a horizontal edge exactly
    // on a row of pixel centres, and far-away vertices as big as the renderer lets through.
    for (int range : {256 * 40, 256 * 400, 1 << 28}) {
        std::uniform_int_distribution<std::int64_t> d(-range / 4, range);
        for (int i = 0; i < 400; ++i) {
            std::array<std::int64_t, 6> t{d(rng), d(rng), d(rng), d(rng), d(rng), d(rng)};
            if (i % 4 == 0)
                t[3] = t[1] = t[1] / 256 * 256;
            triangles.push_back(t);
        }
    }
    int rows = 0, covered_rows = 0;
    for (const auto& t : triangles) {
        const std::int64_t xs[3] = {t[0], t[2], t[4]}, ys[3] = {t[1], t[3], t[5]};
        TriangleRaster r;
        if (!r.setup(xs, ys, 90, 70))
            continue;
        TriangleRaster::RowWalker w = r.walk(r.rows().y0);
        // fill(), as the renderer calls it, in batches of 5 rows so batch boundaries are crossed.
        TriangleRaster::RowWalker batched = r.walk(r.rows().y0);
        Span batch[5];
        for (int y = r.rows().y0; y < r.rows().y1; ++y, w.next()) {
            const int in_batch = (y - r.rows().y0) % 5;
            if (in_batch == 0)
                batched.fill(batch, r.rows().y1 - y < 5 ? r.rows().y1 - y : 5);
            const Span direct = r.span(y), walked = w.span(), filled = batch[in_batch];
            const bool empty = direct.x0 >= direct.x1;
            ++rows;
            covered_rows += empty ? 0 : 1;
            if (empty) {
                CHECK(walked.x0 >= walked.x1);
                CHECK(filled.x0 >= filled.x1);
            } else {
                CHECK((walked.x0 == direct.x0 && walked.x1 == direct.x1));
                CHECK((filled.x0 == direct.x0 && filled.x1 == direct.x1));
            }
        }
    }
    CHECK(covered_rows > 2000);  // the cases really cover rows
    CHECK(rows > covered_rows);  // and include rows a horizontal edge or the clip empties
}
