#include "frame_limits.h"

#include "float_renderer.h"

#include <algorithm>
#include <cmath>

namespace aam {

namespace {

// The trainer's margin around the mean shape (buildReferenceFrame), plus one pixel of rounding.
constexpr double kFrameMargin = kBorderFill + 1 + 1;

bool insideFrame(double x, double y, const ReferenceFrame& f)
{
    return x >= 0 && y >= 0 && x <= f.width && y <= f.height;
}

std::string shapeProblem(const ReferenceFrame& f)
{
    double maxx = 0, maxy = 0;
    for (Eigen::Index k = 0; 2 * k + 1 < f.mean_shape.size(); ++k) {
        const double x = f.mean_shape[2 * k], y = f.mean_shape[2 * k + 1];
        if (!insideFrame(x, y, f))
            return "mean shape point " + std::to_string(k) + " lies outside the reference frame";
        maxx = std::max(maxx, x);
        maxy = std::max(maxy, y);
    }
    if (f.width > maxx + kFrameMargin + 1 || f.height > maxy + kFrameMargin + 1)
        return "the reference frame is larger than its mean shape and border";
    for (std::size_t i = 0; i < f.samples.size(); ++i)
        if (!insideFrame(f.samples[i].x, f.samples[i].y, f))
            return "sample " + std::to_string(i) + " lies outside the reference frame";
    return "";
}

// The pixels rasterTriangle visits for a triangle: its bounding box, clipped to the frame.
std::int64_t boxPixels(const Triangle& t, const ReferenceFrame& f)
{
    const SamplePoint &a = f.samples[std::size_t(t[0])], &b = f.samples[std::size_t(t[1])],
                      &c = f.samples[std::size_t(t[2])];
    const double x0 = std::max(0.0, std::ceil(std::min({a.x, b.x, c.x})));
    const double x1 = std::min(f.width - 1.0, std::floor(std::max({a.x, b.x, c.x})));
    const double y0 = std::max(0.0, std::ceil(std::min({a.y, b.y, c.y})));
    const double y1 = std::min(f.height - 1.0, std::floor(std::max({a.y, b.y, c.y})));
    return x1 < x0 || y1 < y0 ? 0 : std::int64_t(x1 - x0 + 1) * std::int64_t(y1 - y0 + 1);
}

std::string subdivisionProblem(const ReferenceFrame& f, std::int64_t pixels)
{
    const std::int64_t triangles = std::int64_t(f.sample_triangles.size());
    if (f.subdivisions < 0 || f.subdivisions > 12 ||
        triangles != std::int64_t(f.triangles.size()) << (2 * f.subdivisions))
        return "the subdivided mesh has " + std::to_string(triangles) + " triangles, not 4^" +
               std::to_string(f.subdivisions) + " times the mesh's " + std::to_string(f.triangles.size());
    if (pixels > kPixelsPerSampleTriangle * std::max<std::int64_t>(triangles, 1))
        return "the " + std::to_string(f.width) + "x" + std::to_string(f.height) + " reference frame has more than " +
               std::to_string(kPixelsPerSampleTriangle) + " pixels for each of its " + std::to_string(triangles) +
               " subdivided triangles (use more subdivision rounds or a smaller face width)";
    std::int64_t boxes = 0;
    for (const Triangle& t : f.sample_triangles)
        boxes += boxPixels(t, f);
    if (boxes > kBoxPixelsPerFramePixel * pixels)
        return "the subdivided triangles overlap: their boxes cover the reference frame " +
               std::to_string(boxes / std::max<std::int64_t>(pixels, 1)) + " times";
    return "";
}

}  // namespace

std::string frameSizeProblem(const ReferenceFrame& f)
{
    const std::string size = std::to_string(f.width) + "x" + std::to_string(f.height);
    if (f.width < 1 || f.height < 1 || f.width > kMaxFrameSide || f.height > kMaxFrameSide)
        return "the reference frame is " + size + " pixels (each side must be 1.." + std::to_string(kMaxFrameSide) + ")";
    const std::int64_t pixels = std::int64_t(f.width) * f.height;
    if (pixels > kMaxFramePixels)
        return "the reference frame is " + size + " pixels (at most " + std::to_string(kMaxFramePixels) + " in all)";
    if (std::string problem = shapeProblem(f); !problem.empty())
        return problem;
    if (f.sampling == Sampling::Dense) {
        if (pixels > kDensePixelsPerSample * std::int64_t(f.samples.size()) + 4096)
            return "the " + size + " reference frame is too large for its " + std::to_string(f.samples.size()) +
                   " dense samples (at most " + std::to_string(kDensePixelsPerSample) + " pixels a sample)";
        return "";
    }
    return subdivisionProblem(f, pixels);
}

}  // namespace aam
