// The mesh over the landmarks and its subdivision into sample points.
#pragma once

#include "aam_model.h"

#include <string>
#include <vector>

namespace aam {

// Delaunay triangulation of a shape's points (OpenCV Subdiv2D); triangles listed with a
// positive orientation in image coordinates.
std::vector<Triangle> delaunay(const Shape& shape);

// Reads a mesh file: one triangle a line, three 0-based point indices separated by commas
// and/or spaces (as data/cootes/triangles.txt). Errors name the file and line.
std::vector<Triangle> readMesh(const std::string& path, int point_count);
std::vector<Triangle> parseMesh(const std::string& text, const std::string& path, int point_count);

// Checks a mesh against a shape: indices in range, no repeated or degenerate triangle.
void checkMesh(const std::string& what, const std::vector<Triangle>& mesh, const Shape& shape);

// K rounds of midpoint subdivision: every edge split at its midpoint, every triangle into four.
// Each new point is fixed in barycentric terms of its base triangle, so it follows any shape.
// After a round the point count is V + E of the mesh before it.
struct Subdivision {
    std::vector<SamplePoint> points;
    std::vector<Triangle> triangles;  // over point indices
};
Subdivision subdivide(const Shape& shape, const std::vector<Triangle>& mesh, int rounds);

// Every reference-frame pixel whose centre lies inside the mesh, as a sample point.
std::vector<SamplePoint> densePixels(const Shape& shape, const std::vector<Triangle>& mesh, int width, int height);

// Where a sample point lies for a given shape.
inline void samplePosition(const SamplePoint& p, const std::vector<Triangle>& mesh, const Shape& shape, double& x,
                           double& y)
{
    const Triangle& t = mesh[std::size_t(p.triangle)];
    x = p.w0 * shape[2 * t[0]] + p.w1 * shape[2 * t[1]] + p.w2 * shape[2 * t[2]];
    y = p.w0 * shape[2 * t[0] + 1] + p.w1 * shape[2 * t[1] + 1] + p.w2 * shape[2 * t[2] + 1];
}

}  // namespace aam
