#include "landmarks.h"

#include "error.h"
#include "file_io.h"

#include <cmath>
#include <cstdio>
#include <sstream>
#include <vector>

namespace aam {

namespace {

std::string trim(const std::string& s)
{
    auto b = s.find_first_not_of(" \t\r\n");
    if (b == std::string::npos)
        return "";
    auto e = s.find_last_not_of(" \t\r\n");
    return s.substr(b, e - b + 1);
}

// The lines of a text file, without a UTF-8 byte order mark some editors put before the first
// (it would otherwise be part of the first key, e.g. of `n_points`).
std::vector<std::string> lines(const std::string& text)
{
    std::vector<std::string> out;
    const std::string bom = "\xEF\xBB\xBF";
    std::istringstream in(text.rfind(bom, 0) == 0 ? text.substr(bom.size()) : text);
    std::string line;
    while (std::getline(in, line))
        out.push_back(line);
    return out;
}

// Parses a whole token as a finite double; false if it is not one.
bool parseNumber(const std::string& token, double& value)
{
    if (token.empty())
        return false;
    char* end = nullptr;
    value = std::strtod(token.c_str(), &end);
    return end == token.c_str() + token.size() && std::isfinite(value);
}

std::vector<std::string> tokens(const std::string& line)
{
    std::vector<std::string> out;
    std::istringstream in(line);
    std::string t;
    while (in >> t)
        out.push_back(t);
    return out;
}

}  // namespace

Shape readPts(const std::string& path)
{
    return parsePts(readFileText(path), path);
}

Shape parsePts(const std::string& text, const std::string& path)
{
    const auto all = lines(text);
    int expected = -1;
    std::size_t i = 0;
    // Header: "key: value" lines up to the opening brace; n_points is required.
    for (; i < all.size(); ++i) {
        std::string line = trim(all[i]);
        if (line.empty())
            continue;
        if (line == "{")
            break;
        auto colon = line.find(':');
        if (colon == std::string::npos)
            failAt(path, int(i + 1), "expected 'key: value' or '{', found '" + line + "'");
        std::string key = trim(line.substr(0, colon));
        std::string value = trim(line.substr(colon + 1));
        if (key == "n_points") {
            double n = 0;
            if (!parseNumber(value, n) || n < 1 || n > 100000 || n != std::floor(n))
                failAt(path, int(i + 1), "n_points must be a positive whole number, found '" + value + "'");
            expected = int(n);
        }
    }
    if (i == all.size())
        failAt(path, 0, "no '{' opening the point list");
    if (expected < 0)
        failAt(path, int(i + 1), "no n_points line before '{'");
    std::vector<double> xy;
    for (++i; i < all.size(); ++i) {
        std::string line = trim(all[i]);
        if (line.empty())
            continue;
        if (line == "}") {
            if (int(xy.size() / 2) != expected)
                failAt(path, int(i + 1), "n_points says " + std::to_string(expected) + " but the list has " +
                                             std::to_string(xy.size() / 2) + " points");
            Shape s(xy.size());
            for (std::size_t k = 0; k < xy.size(); ++k)
                s[Eigen::Index(k)] = xy[k];
            return s;
        }
        auto t = tokens(line);
        double x = 0, y = 0;
        if (t.size() != 2 || !parseNumber(t[0], x) || !parseNumber(t[1], y))
            failAt(path, int(i + 1), "expected two finite numbers 'x y', found '" + line + "'");
        xy.push_back(x);
        xy.push_back(y);
    }
    failAt(path, int(all.size()), "the point list is not closed with '}' (file truncated?)");
}

Shape readAsf(const std::string& path, int image_width, int image_height)
{
    return parseAsf(readFileText(path), path, image_width, image_height);
}

Shape parseAsf(const std::string& text, const std::string& path, int image_width, int image_height)
{
    const auto all = lines(text);
    int expected = -1;
    std::vector<double> xy;
    for (std::size_t i = 0; i < all.size(); ++i) {
        std::string line = trim(all[i]);
        if (line.empty() || line[0] == '#')
            continue;
        auto t = tokens(line);
        if (expected < 0) {
            double n = 0;
            if (t.size() != 1 || !parseNumber(t[0], n) || n < 1 || n > 100000 || n != std::floor(n))
                failAt(path, int(i + 1), "expected the number of points, found '" + line + "'");
            expected = int(n);
            continue;
        }
        if (int(xy.size() / 2) == expected)
            break;  // the host image name and anything after the points
        // <path#> <type> <x rel.> <y rel.> <point#> <connects from> <connects to> ...
        double x = 0, y = 0, index = 0;
        if (t.size() < 7 || !parseNumber(t[2], x) || !parseNumber(t[3], y) || !parseNumber(t[4], index))
            failAt(path, int(i + 1), "expected a point line '<path> <type> <x> <y> <point#> <from> <to>', found '" +
                                         line + "'");
        // Compared as doubles: a huge point number must not be converted to int (undefined).
        if (index != double(xy.size() / 2))
            failAt(path, int(i + 1), "point number " + t[4] + " out of order (expected " +
                                         std::to_string(xy.size() / 2) + ")");
        if (x < 0 || x > 1 || y < 0 || y > 1)
            failAt(path, int(i + 1), "relative coordinates must lie in [0, 1], found '" + t[2] + " " + t[3] + "'");
        xy.push_back(x * image_width);
        xy.push_back(y * image_height);
    }
    if (expected < 0)
        failAt(path, 0, "no point count (not an .asf file?)");
    if (int(xy.size() / 2) != expected)
        failAt(path, int(all.size()), "the header says " + std::to_string(expected) + " points but the file has " +
                                          std::to_string(xy.size() / 2) + " (file truncated?)");
    Shape s(xy.size());
    for (std::size_t k = 0; k < xy.size(); ++k)
        s[Eigen::Index(k)] = xy[k];
    return s;
}

Shape readLandmarks(const std::string& path, int image_width, int image_height)
{
    auto dot = path.rfind('.');
    std::string ext = dot == std::string::npos ? "" : path.substr(dot);
    if (ext == ".pts")
        return readPts(path);
    if (ext == ".asf")
        return readAsf(path, image_width, image_height);
    failAt(path, 0, "unknown landmark format (expected .pts or .asf)");
}

std::string ptsText(const Shape& shape)
{
    std::string out = "version: 1\nn_points: " + std::to_string(pointCount(shape)) + "\n{\n";
    char buf[64];
    for (int k = 0; k < pointCount(shape); ++k) {
        std::snprintf(buf, sizeof buf, "%.7f %.7f\n", shape[2 * k], shape[2 * k + 1]);
        out += buf;
    }
    return out + "}\n";
}

void writePts(const std::string& path, const Shape& shape)
{
    writeFileAtomic(path, ptsText(shape));
}

void checkInsideImage(const std::string& path, const Shape& shape, int width, int height)
{
    for (int k = 0; k < pointCount(shape); ++k) {
        double x = shape[2 * k], y = shape[2 * k + 1];
        if (!std::isfinite(x) || !std::isfinite(y) || x < 0 || y < 0 || x > width || y > height) {
            char buf[160];
            std::snprintf(buf, sizeof buf, "point %d (%.2f, %.2f) lies outside the %dx%d image", k, x, y, width,
                          height);
            failAt(path, 0, buf);
        }
    }
}

Shape centred(const Shape& s)
{
    const int n = pointCount(s);
    double cx = 0, cy = 0;
    for (int k = 0; k < n; ++k) {
        cx += s[2 * k];
        cy += s[2 * k + 1];
    }
    Shape out = s;
    if (n == 0)
        return out;
    cx /= n;
    cy /= n;
    for (int k = 0; k < n; ++k) {
        out[2 * k] -= cx;
        out[2 * k + 1] -= cy;
    }
    return out;
}

double rmsRadius(const Shape& s)
{
    return pointCount(s) > 0 ? std::sqrt(centred(s).squaredNorm() / pointCount(s)) : 0.0;
}

namespace {

// "#pose FRAME YAW PITCH ROLL" (degrees), which must follow the line of its frame.
Eigen::Vector3d parsePoseLine(const std::string& line, const std::string& path, int number,
                              const std::optional<long>& frame_before)
{
    std::istringstream s(line.substr(5));
    long frame = 0;
    Eigen::Vector3d angles;
    std::string rest;
    if (!(s >> frame >> angles[0] >> angles[1] >> angles[2]) || (s >> rest))
        failAt(path, number, "is not '#pose FRAME YAW PITCH ROLL' (degrees)");
    if (!frame_before || *frame_before != frame)
        failAt(path, number, "gives the pose of frame " + std::to_string(frame) +
                                 (frame_before ? ", not of the frame on the line before it (" + std::to_string(*frame_before) + ")"
                                               : ", but follows no frame's line (or another #pose line)"));
    for (int i = 0; i < 3; ++i)
        if (!(std::fabs(angles[i]) <= 180))
            failAt(path, number, "has an angle that is not a number of degrees within +-180");
    return angles;
}

}  // namespace

TrackedLandmarks parseTrackedLandmarks(const std::string& text, const std::string& path)
{
    std::istringstream in(text);
    TrackedLandmarks t;
    std::string line;
    int points = -1;
    // The frame line a "#pose" line may follow: its frame number, and whether it was tracked.
    std::optional<long> pose_frame;
    bool pose_frame_tracked = false;
    for (int number = 1; std::getline(in, line); ++number) {
        if (line.rfind("#pose ", 0) == 0 || line.rfind("#pose\t", 0) == 0 || line == "#pose") {
            const Eigen::Vector3d angles = parsePoseLine(line, path, number, pose_frame);
            if (pose_frame_tracked)
                t.angles.back() = angles;
            pose_frame.reset();  // one a frame
            continue;
        }
        if (line.empty() || line[0] == '#')
            continue;
        std::istringstream s(line);
        long frame = 0;
        int tracked = 0;
        double residual = 0;
        if (!(s >> frame >> tracked >> residual) || (tracked != 0 && tracked != 1))
            failAt(path, number, "is not 'FRAME TRACKED RESIDUAL x1 y1 ...' (aam-track --landmarks-out)");
        std::vector<double> xy;
        double v = 0;
        while (s >> v)
            xy.push_back(v);
        if (!s.eof())
            failAt(path, number, "has a coordinate that is not a number");
        if (xy.size() < 8 || xy.size() % 2 != 0)
            failAt(path, number, "has " + std::to_string(xy.size()) + " coordinates, not an even number of at least 8");
        if (points >= 0 && int(xy.size() / 2) != points)
            failAt(path, number, "has " + std::to_string(xy.size() / 2) + " points, the lines before " +
                                     std::to_string(points));
        points = int(xy.size() / 2);
        for (double c : xy)
            if (!std::isfinite(c))
                failAt(path, number, "has a coordinate that is not finite");
        pose_frame = frame;
        pose_frame_tracked = tracked != 0;
        if (!tracked)
            continue;
        t.frame.push_back(frame);
        t.points.push_back(Eigen::Map<const Eigen::VectorXd>(xy.data(), Eigen::Index(xy.size())));
        t.angles.emplace_back();
    }
    if (points < 0)
        failAt(path, 0, "has no frame (aam-track --landmarks-out writes one line a frame)");
    return t;
}

TrackedLandmarks readTrackedLandmarks(const std::string& path)
{
    return parseTrackedLandmarks(readFileText(path), path);
}

}  // namespace aam
