#include "mesh.h"

#include "error.h"
#include "file_io.h"
#include "triangle_raster.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <opencv2/imgproc.hpp>
#include <set>
#include <sstream>

namespace aam {

namespace {

double signedArea(const Shape& s, const Triangle& t)
{
    double ax = s[2 * t[0]], ay = s[2 * t[0] + 1];
    double bx = s[2 * t[1]], by = s[2 * t[1] + 1];
    double cx = s[2 * t[2]], cy = s[2 * t[2] + 1];
    return 0.5 * ((bx - ax) * (cy - ay) - (by - ay) * (cx - ax));
}

Triangle positivelyOriented(const Shape& s, Triangle t)
{
    if (signedArea(s, t) < 0)
        std::swap(t[1], t[2]);
    return t;
}

}  // namespace

std::vector<Triangle> delaunay(const Shape& shape)
{
    const int n = pointCount(shape);
    double minx = 1e300, miny = 1e300, maxx = -1e300, maxy = -1e300;
    for (int k = 0; k < n; ++k) {
        minx = std::min(minx, shape[2 * k]);
        maxx = std::max(maxx, shape[2 * k]);
        miny = std::min(miny, shape[2 * k + 1]);
        maxy = std::max(maxy, shape[2 * k + 1]);
    }
    // Subdiv2D wants a bounding rectangle strictly containing the points.
    cv::Rect2f bounds(float(minx - 10), float(miny - 10), float(maxx - minx + 20), float(maxy - miny + 20));
    cv::Subdiv2D subdiv(bounds);
    std::map<std::pair<float, float>, int> index;
    for (int k = 0; k < n; ++k) {
        const cv::Point2f p{float(shape[2 * k]), float(shape[2 * k + 1])};
        if (index.count({p.x, p.y}))
            fail("Delaunay triangulation: points " + std::to_string(index[{p.x, p.y}]) + " and " +
                 std::to_string(k) + " of the mean shape coincide");
        index[{p.x, p.y}] = k;
        subdiv.insert(p);
    }
    std::vector<cv::Vec6f> list;
    subdiv.getTriangleList(list);
    std::vector<Triangle> mesh;
    for (const auto& v : list) {
        Triangle t{};
        bool inside = true;
        for (int c = 0; c < 3 && inside; ++c) {
            auto it = index.find({v[2 * c], v[2 * c + 1]});
            if (it == index.end())
                inside = false;  // a triangle touching Subdiv2D's outer virtual vertices
            else
                t[std::size_t(c)] = it->second;
        }
        if (inside && std::fabs(signedArea(shape, t)) > 1e-12)
            mesh.push_back(positivelyOriented(shape, t));
    }
    if (mesh.empty())
        fail("Delaunay triangulation of the mean shape produced no triangles (collinear points?)");
    return mesh;
}

std::vector<Triangle> readMesh(const std::string& path, int point_count)
{
    return parseMesh(readFileText(path), path, point_count);
}

std::vector<Triangle> parseMesh(const std::string& text, const std::string& path, int point_count)
{
    std::istringstream in(text);
    std::string line;
    std::vector<Triangle> mesh;
    for (int number = 1; std::getline(in, line); ++number) {
        std::replace(line.begin(), line.end(), ',', ' ');
        std::istringstream fields(line);
        std::vector<std::string> tokens;
        for (std::string t; fields >> t;)
            tokens.push_back(t);
        if (tokens.empty() || tokens[0][0] == '#')
            continue;
        if (tokens.size() != 3)
            failAt(path, number, "expected three point indices, found " + std::to_string(tokens.size()) + " fields");
        Triangle t{};
        for (int c = 0; c < 3; ++c) {
            char* end = nullptr;
            long v = std::strtol(tokens[std::size_t(c)].c_str(), &end, 10);
            if (*end != '\0' || v < 0 || v >= point_count)
                failAt(path, number, "point index '" + tokens[std::size_t(c)] + "' is not in 0.." +
                                         std::to_string(point_count - 1));
            t[std::size_t(c)] = int(v);
        }
        mesh.push_back(t);
    }
    if (mesh.empty())
        failAt(path, 0, "no triangles");
    return mesh;
}

void checkMesh(const std::string& what, const std::vector<Triangle>& mesh, const Shape& shape)
{
    std::set<Triangle> seen;
    for (std::size_t i = 0; i < mesh.size(); ++i) {
        Triangle t = mesh[i];
        for (int v : t)
            if (v < 0 || v >= pointCount(shape))
                failAt(what, 0, "triangle " + std::to_string(i) + " uses point " + std::to_string(v) +
                                    " but the shapes have " + std::to_string(pointCount(shape)) + " points");
        if (std::fabs(signedArea(shape, t)) < 1e-9)
            failAt(what, 0, "triangle " + std::to_string(i) + " is degenerate on the mean shape");
        std::sort(t.begin(), t.end());
        if (!seen.insert(t).second)
            failAt(what, 0, "triangle " + std::to_string(i) + " is listed twice");
    }
}

Subdivision subdivide(const Shape& shape, const std::vector<Triangle>& mesh, int rounds)
{
    // Each point: its base triangle and barycentric weights there. A sub-triangle keeps the base
    // triangle it lies in and its corners' weights in that base triangle.
    struct SubTriangle {
        int base;
        std::array<int, 3> corner;
        std::array<std::array<double, 3>, 3> weight;
    };
    Subdivision out;
    const int n = pointCount(shape);
    out.points.resize(std::size_t(n));
    std::vector<bool> placed(std::size_t(n), false);
    std::vector<SubTriangle> current;
    for (std::size_t i = 0; i < mesh.size(); ++i) {
        Triangle t = positivelyOriented(shape, mesh[i]);
        SubTriangle s{int(i), {t[0], t[1], t[2]}, {}};
        for (int c = 0; c < 3; ++c) {
            s.weight[std::size_t(c)] = {0, 0, 0};
            // weights are w.r.t. mesh[i]'s own vertex order
            for (int v = 0; v < 3; ++v)
                if (mesh[i][std::size_t(v)] == t[std::size_t(c)])
                    s.weight[std::size_t(c)][std::size_t(v)] = 1;
            int p = t[std::size_t(c)];
            if (!placed[std::size_t(p)]) {
                const auto& w = s.weight[std::size_t(c)];
                out.points[std::size_t(p)] = SamplePoint{int(i), w[0], w[1], w[2], 0, 0};
                placed[std::size_t(p)] = true;
            }
        }
        current.push_back(s);
    }
    for (int p = 0; p < n; ++p)
        if (!placed[std::size_t(p)])
            fail("subdivision: point " + std::to_string(p) + " is in no triangle of the mesh");
    for (int round = 0; round < rounds; ++round) {
        std::map<std::pair<int, int>, int> midpoint;
        std::vector<SubTriangle> next;
        next.reserve(current.size() * 4);
        for (const auto& s : current) {
            std::array<int, 3> mid{};
            std::array<std::array<double, 3>, 3> mid_weight{};
            for (int e = 0; e < 3; ++e) {
                int a = e, b = (e + 1) % 3;
                for (int v = 0; v < 3; ++v)
                    mid_weight[std::size_t(e)][std::size_t(v)] =
                        0.5 * (s.weight[std::size_t(a)][std::size_t(v)] + s.weight[std::size_t(b)][std::size_t(v)]);
                auto key = std::minmax(s.corner[std::size_t(a)], s.corner[std::size_t(b)]);
                auto it = midpoint.find(key);
                if (it == midpoint.end()) {
                    const auto& w = mid_weight[std::size_t(e)];
                    it = midpoint.emplace(key, int(out.points.size())).first;
                    out.points.push_back(SamplePoint{s.base, w[0], w[1], w[2], 0, 0});
                }
                mid[std::size_t(e)] = it->second;
            }
            // corners c0 c1 c2, midpoints m01 m12 m20: four children, same orientation.
            const auto& c = s.corner;
            const auto& w = s.weight;
            next.push_back({s.base, {c[0], mid[0], mid[2]}, {w[0], mid_weight[0], mid_weight[2]}});
            next.push_back({s.base, {mid[0], c[1], mid[1]}, {mid_weight[0], w[1], mid_weight[1]}});
            next.push_back({s.base, {mid[2], mid[1], c[2]}, {mid_weight[2], mid_weight[1], w[2]}});
            next.push_back({s.base, {mid[0], mid[1], mid[2]}, {mid_weight[0], mid_weight[1], mid_weight[2]}});
        }
        current = std::move(next);
    }
    for (auto& p : out.points)
        samplePosition(p, mesh, shape, p.x, p.y);
    for (const auto& s : current)
        out.triangles.push_back({s.corner[0], s.corner[1], s.corner[2]});
    return out;
}

std::vector<SamplePoint> densePixels(const Shape& shape, const std::vector<Triangle>& mesh, int width, int height)
{
    std::vector<SamplePoint> pixels;
    for (std::size_t i = 0; i < mesh.size(); ++i) {
        const Triangle& t = mesh[i];
        rasterTriangle(shape[2 * t[0]], shape[2 * t[0] + 1], shape[2 * t[1]], shape[2 * t[1] + 1], shape[2 * t[2]],
                       shape[2 * t[2] + 1], width, height, [&](int x, int y, double w0, double w1, double w2) {
                           pixels.push_back(SamplePoint{int(i), w0, w1, w2, double(x), double(y)});
                       });
    }
    // Row-major order keeps texture vectors in reading order (and memory access local).
    std::sort(pixels.begin(), pixels.end(), [](const SamplePoint& a, const SamplePoint& b) {
        return a.y != b.y ? a.y < b.y : a.x < b.x;
    });
    return pixels;
}

}  // namespace aam
