// Triangle coverage with exact edge functions (used by the renderer; exposed for its tests).
// Vertices are in 1/256 pixel (int64); pixel (x, y) is covered when its centre (x, y) lies inside
// the triangle; a centre exactly on an edge belongs to one side only (the float renderer's rule:
// bottom and right edges), so triangles sharing an edge never both draw a pixel and never leave
// a crack.
#pragma once

#include <cstdint>

namespace aamrt {

inline constexpr int kSubpixelBits = 8;

struct Span {
    int x0, x1;  // covered pixels x0 <= x < x1 (empty when x0 >= x1)
};

struct TriangleRows {
    int y0 = 0, y1 = 0;  // rows y0 <= y < y1 inside the clip height may be covered
};

class TriangleRaster {
public:
    // Prepares a triangle for rows clipped to [0, height) and columns to [0, width). Returns
    // false when the triangle has no area.
    bool setup(const std::int64_t* x, const std::int64_t* y, int width, int height);
    TriangleRows rows() const { return rows_; }
    Span span(int row) const;

    // The same spans row after row without a division per row: each edge's floor quotient and
    // remainder are stepped by the per-row increment (start(y0), then span() and next() per row).
    class RowWalker {
    public:
        Span span() const;
        void next();

    private:
        friend class TriangleRaster;
        struct EdgeStep {
            std::int64_t q, rem, dq, dr, den;  // q = floor(r / den), 0 <= rem < den; r grows by dq*den + dr a row
            std::int64_t r, d;                 // den == 0 (a horizontal edge): r itself, and its step
            int sign;                          // +1: lower bound on x, -1: upper bound, 0: horizontal
        };
        EdgeStep edges_[3]{};
        int width_ = 0;
    };
    RowWalker walk(int row) const;

private:
    struct Edge {
        std::int64_t a, b, c;  // E(X, Y) = a*X + b*Y + c over subpixel coordinates, > 0 inside
    };
    Edge edges_[3]{};
    TriangleRows rows_{};
    int width_ = 0;
};

}  // namespace aamrt
