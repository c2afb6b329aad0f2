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

    // The same spans row after row without a division per row: each sloped edge's floor
    // quotient and remainder are stepped by the per-row increment (walk(y0), then span() and
    // next() per row). Inline and branch-free because the renderer calls them for every row of
    // every triangle: the left bound is the larger of at most two edges' quotients, the right
    // bound the smaller of at most two (a missing edge is a dummy that never binds), and a
    // horizontal edge becomes a range of rows.
    class RowWalker {
    public:
        Span span() const
        {
            const std::int64_t q_left = left_[0].q < left_[1].q ? left_[0].q : left_[1].q;
            const std::int64_t q_right = right_[0].q < right_[1].q ? right_[0].q : right_[1].q;
            return bounds(q_left, q_right, width_, row_ >= first_row_ && row_ < end_row_);
        }
        void next()
        {
            ++row_;
            left_[0].step(), left_[1].step(), right_[0].step(), right_[1].step();
        }
        // The spans of the next `count` rows into `out`, as span() and next() row by row: a loop
        // of its own, so the edges stay in registers (beside a span sampler they are spilled).
        void fill(Span* out, int count)
        {
            if (lefts_ == 2)
                fillWith<2, 1>(out, count);
            else if (rights_ == 2)
                fillWith<1, 2>(out, count);
            else
                fillWith<1, 1>(out, count);
        }

    private:
        friend class TriangleRaster;
        struct EdgeStep {
            // q = floor(r / den) with 0 <= rem < den, r the edge function at this row's X = 0;
            // r grows by dq * den + dr a row, kept folded as what a row adds: dq + 1 (less one
            // without a carry) and dr - den. A dummy edge: q = +-2^62, dq = dr = 0, den = 1.
            std::int64_t q = 0, rem = 0, dq_plus_one = 1, dr_minus_den = -1, den = 1;
            // Branch-free: the carry follows the edge's slope, a pattern branch prediction
            // misses often enough to cost more than the arithmetic.
            void step()
            {
                const std::int64_t over = rem + dr_minus_den;  // >= 0: carry
                const std::int64_t no_carry = over >> 63;        // all ones when over < 0
                rem = over + (den & no_carry);
                q += dq_plus_one + no_carry;
            }
        };
        // A row's span from the smallest left and right quotients: left bound ceil(-r / k) =
        // -q (k > 0), right bound floor(r / -k) + 1, clipped to [0, width); empty outside the
        // rows a horizontal edge allows.
        static Span bounds(std::int64_t q_left, std::int64_t q_right, std::int64_t width, bool row_allowed)
        {
            std::int64_t lo = -q_left, hi = q_right + 1;
            lo = lo > 0 ? lo : 0;
            hi = hi < width ? hi : width;
            const bool inside = row_allowed && lo < hi;
            return Span{inside ? int(lo) : 0, inside ? int(hi) : 0};
        }
        // fill() with only the real edges: L lower and R upper bounds (a triangle has three
        // edges, or two beside a horizontal one), the dummies neither stepped nor compared.
        template <int L, int R>
        void fillWith(Span* out, int count)
        {
            // Locals, not members: the stores to `out` could alias them and force reloads.
            EdgeStep l0 = left_[0], l1 = left_[1], r0 = right_[0], r1 = right_[1];
            // Rows allowed by a horizontal edge, as indices into this batch: [begin, end).
            const std::int64_t begin = first_row_ - row_, end = end_row_ - row_;
            const std::int64_t width = width_;
            for (int i = 0; i < count; ++i) {
                std::int64_t q_left = l0.q, q_right = r0.q;
                if constexpr (L == 2)
                    q_left = l1.q < q_left ? l1.q : q_left;
                if constexpr (R == 2)
                    q_right = r1.q < q_right ? r1.q : q_right;
                out[i] = bounds(q_left, q_right, width, i >= begin && i < end);
                l0.step(), r0.step();
                if constexpr (L == 2)
                    l1.step();
                if constexpr (R == 2)
                    r1.step();
            }
            left_[0] = l0, left_[1] = l1, right_[0] = r0, right_[1] = r1;
            row_ += count;
        }
        EdgeStep left_[2], right_[2];
        std::int64_t row_ = 0, first_row_ = 0, end_row_ = 0;  // rows a horizontal edge allows
        std::int64_t width_ = 0;
        int lefts_ = 0, rights_ = 0;  // real edges on each side (1 or 2)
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
