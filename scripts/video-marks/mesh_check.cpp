// Checks a triangle mesh over 68-point shapes: which triangles fold over (change orientation) in
// which training shapes. Without --mesh it checks the trainer's default, the Delaunay
// triangulation of the mean shape (model/mesh.cpp's, which it links), and can write it. Draws
// the mesh over the mean shape for a look. A tool around the product, not part of the build.
//
//   mesh_check [--mesh TRIANGLES.txt | --from SHAPE.pts] [--write OUT.txt] [--draw OUT.png] POINTS.pts...
//
// --from triangulates that shape instead of the mean (an open-mouth frame gives the mouth a
// topology that survives the mouth closing: outer lip to inner lip of the same lip, never across).
#include "pts_reader.h"

#include "mesh.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <array>
#include <cmath>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace {

using Shape = std::vector<cv::Point2d>;
using Triangle = std::array<int, 3>;

Shape readPts(const std::string& path) { return readPtsPoints(path); }

// Centred, unit norm.
Shape normalised(Shape s)
{
    cv::Point2d c(0, 0);
    for (const auto& p : s)
        c += p;
    c *= 1.0 / double(s.size());
    double norm = 0;
    for (auto& p : s) {
        p -= c;
        norm += p.dot(p);
    }
    for (auto& p : s)
        p *= 1.0 / std::sqrt(norm);
    return s;
}

// The rotation (and scale) that best maps s onto target, both centred.
Shape alignedTo(const Shape& s, const Shape& target)
{
    double a = 0, b = 0, n = 0;
    for (std::size_t i = 0; i < s.size(); ++i) {
        a += s[i].x * target[i].x + s[i].y * target[i].y;
        b += s[i].x * target[i].y - s[i].y * target[i].x;
        n += s[i].dot(s[i]);
    }
    a /= n;
    b /= n;
    Shape out(s.size());
    for (std::size_t i = 0; i < s.size(); ++i)
        out[i] = {a * s[i].x - b * s[i].y, b * s[i].x + a * s[i].y};
    return out;
}

Shape procrustesMean(const std::vector<Shape>& shapes)
{
    Shape mean = normalised(shapes.front());
    for (int iteration = 0; iteration < 20; ++iteration) {
        Shape sum(mean.size(), {0, 0});
        for (const auto& s : shapes) {
            const Shape a = alignedTo(normalised(s), mean);
            for (std::size_t i = 0; i < sum.size(); ++i)
                sum[i] += a[i];
        }
        mean = alignedTo(normalised(sum), mean);
    }
    return mean;
}

double signedArea(const Shape& s, const Triangle& t)
{
    const cv::Point2d u = s[t[1]] - s[t[0]], v = s[t[2]] - s[t[0]];
    return 0.5 * (u.x * v.y - u.y * v.x);
}

// The trainer's own triangulation (model/mesh.cpp), on these points.
std::vector<Triangle> delaunay(const Shape& shape)
{
    aam::Shape points(2 * Eigen::Index(shape.size()));
    for (std::size_t k = 0; k < shape.size(); ++k)
        points[2 * Eigen::Index(k)] = shape[k].x, points[2 * Eigen::Index(k) + 1] = shape[k].y;
    std::vector<Triangle> mesh;
    for (const aam::Triangle& t : aam::delaunay(points))
        mesh.push_back({t[0], t[1], t[2]});
    return mesh;
}

std::vector<Triangle> readMesh(const std::string& path)
{
    std::ifstream in(path);
    std::string line;
    std::vector<Triangle> mesh;
    while (std::getline(in, line)) {
        for (auto& c : line)
            if (c == ',')
                c = ' ';
        std::istringstream fields(line);
        Triangle t;
        if (fields >> t[0] >> t[1] >> t[2])
            mesh.push_back(t);
    }
    return mesh;
}

}  // namespace

int main(int argc, char** argv)
{
    std::string mesh_path, write_path, draw_path, from_path;
    std::vector<std::string> files;
    for (int i = 1; i < argc; ++i) {
        const std::string arg = argv[i];
        if (arg == "--mesh" && i + 1 < argc)
            mesh_path = argv[++i];
        else if (arg == "--from" && i + 1 < argc)
            from_path = argv[++i];
        else if (arg == "--write" && i + 1 < argc)
            write_path = argv[++i];
        else if (arg == "--draw" && i + 1 < argc)
            draw_path = argv[++i];
        else
            files.push_back(arg);
    }
    std::vector<Shape> shapes;
    for (const auto& f : files) {
        shapes.push_back(readPts(f));
        if (shapes.back().size() != 68) {
            std::cerr << f << ": expected 68 points\n";
            return 1;
        }
    }
    if (shapes.empty()) {
        std::cerr << "usage: mesh_check [--mesh T.txt] [--write OUT.txt] [--draw OUT.png] POINTS.pts...\n";
        return 2;
    }
    const Shape mean = procrustesMean(shapes);
    std::vector<Triangle> mesh = !mesh_path.empty()   ? readMesh(mesh_path)
                                 : !from_path.empty() ? delaunay(readPts(from_path))
                                                      : delaunay(mean);
    for (auto& t : mesh)  // orient every triangle positively on the mean
        if (signedArea(mean, t) < 0)
            std::swap(t[1], t[2]);
    std::cout << mesh.size() << " triangles\n";
    // Folded: turned over by more than half a square pixel. Flat (within that): a closed mouth's
    // inner lips on one line, which no mesh over the mouth's opening can avoid and which costs
    // nothing (its samples read along the line).
    int folds = 0, flat = 0;
    for (std::size_t s = 0; s < shapes.size(); ++s)
        for (const auto& t : mesh) {
            const double area = signedArea(shapes[s], t);
            if (area < -0.5) {
                std::cout << "  " << files[s] << ": triangle " << t[0] << "," << t[1] << "," << t[2]
                          << " folds over (" << area << " px2)\n";
                ++folds;
            } else if (area <= 0.5) {
                ++flat;
            }
        }
    std::cout << folds << " folded and " << flat << " flat triangles over " << shapes.size() << " shapes\n";
    if (!write_path.empty()) {
        std::ofstream out(write_path);
        for (const auto& t : mesh)
            out << t[0] << ", " << t[1] << ", " << t[2] << "\n";
    }
    if (!draw_path.empty()) {
        const double scale = 1600, side = 900;
        cv::Mat view(cv::Size{int(side), int(side)}, CV_8UC3, cv::Scalar(255, 255, 255));
        auto at = [&](int i) { return cv::Point2d(mean[i].x * scale + side / 2, mean[i].y * scale + side / 2); };
        for (const auto& t : mesh)
            for (int c = 0; c < 3; ++c)
                cv::line(view, at(t[c]), at(t[(c + 1) % 3]), cv::Scalar(120, 120, 120), 1, cv::LINE_AA);
        for (int i = 0; i < 68; ++i) {
            cv::circle(view, at(i), 3, cv::Scalar(0, 0, 255), -1, cv::LINE_AA);
            cv::putText(view, std::to_string(i), at(i) + cv::Point2d(4, -4), cv::FONT_HERSHEY_PLAIN, 0.9,
                        cv::Scalar(200, 0, 0), 1, cv::LINE_AA);
        }
        cv::imwrite(draw_path, view);
    }
    return folds == 0 ? 0 : 3;
}
