// Draws 68 iBUG points on their photo for checking by eye: the face region (the points' bounding
// box with a margin) enlarged, each point numbered and coloured by its feature group, the
// contours joined. A tool around the product, not part of the build.
//
//   draw IMAGE.png POINTS.pts OUT.png [--width PX] [--compare OTHER.pts]
//
// --compare draws a second set (e.g. a model's fit) as white crosses joined to their marks, for
// a second look where the two disagree.
#include "pts_reader.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

namespace {

struct Group {
    int first, last;
    bool closed;
    cv::Scalar colour;  // BGR
};

// The iBUG 68 groups, as tools/aam/annotate/builtin_templates.cpp names them.
const std::vector<Group> kGroups = {
    {0, 16, false, {0, 200, 255}},    // jaw: orange-yellow
    {17, 21, false, {255, 80, 80}},   // eyebrow (image left): blue
    {22, 26, false, {255, 80, 255}},  // eyebrow (image right): magenta
    {27, 30, false, {0, 255, 0}},     // nose bridge: green
    {31, 35, false, {0, 160, 0}},     // nose base: dark green
    {36, 41, true, {255, 255, 0}},    // eye (image left): cyan
    {42, 47, true, {0, 255, 255}},    // eye (image right): yellow
    {48, 59, true, {0, 0, 255}},      // outer lips: red
    {60, 67, true, {200, 200, 255}},  // inner lips: pink
};

std::vector<cv::Point2f> readPts(const std::string& path)
{
    std::vector<cv::Point2f> points;
    for (const cv::Point2d& p : readPtsPoints(path))
        points.emplace_back(float(p.x), float(p.y));
    return points;
}

}  // namespace

int main(int argc, char** argv)
{
    if (argc < 4) {
        std::cerr << "usage: draw IMAGE.png POINTS.pts OUT.png [--width PX]\n";
        return 2;
    }
    int width = 900;
    std::string compare_path;
    for (int i = 4; i + 1 < argc; i += 2) {
        if (std::string(argv[i]) == "--width")
            width = std::stoi(argv[i + 1]);
        else if (std::string(argv[i]) == "--compare")
            compare_path = argv[i + 1];
    }
    const cv::Mat image = cv::imread(argv[1], cv::IMREAD_COLOR);
    if (image.empty()) {
        std::cerr << argv[1] << ": cannot read\n";
        return 1;
    }
    const std::vector<cv::Point2f> points = readPts(argv[2]);
    if (points.size() != 68) {
        std::cerr << argv[2] << ": expected 68 points, read " << points.size() << "\n";
        return 1;
    }
    cv::Rect box = cv::boundingRect(points);
    const int margin = std::max(box.width, box.height) / 5;
    box = cv::Rect(box.x - margin, box.y - margin, box.width + 2 * margin, box.height + 2 * margin) &
          cv::Rect(0, 0, image.cols, image.rows);
    const double scale = double(width) / box.width;
    cv::Mat view;
    cv::resize(image(box), view, cv::Size(), scale, scale, cv::INTER_CUBIC);
    auto at = [&](int i) {
        return cv::Point2f(float((points[i].x - box.x + 0.5) * scale - 0.5),
                           float((points[i].y - box.y + 0.5) * scale - 0.5));
    };
    for (const auto& g : kGroups) {
        for (int i = g.first; i < g.last; ++i)
            cv::line(view, at(i), at(i + 1), g.colour, 1, cv::LINE_AA);
        if (g.closed)
            cv::line(view, at(g.last), at(g.first), g.colour, 1, cv::LINE_AA);
        for (int i = g.first; i <= g.last; ++i) {
            cv::circle(view, at(i), 3, g.colour, -1, cv::LINE_AA);
            cv::putText(view, std::to_string(i), at(i) + cv::Point2f(4, -4), cv::FONT_HERSHEY_PLAIN,
                        0.9, g.colour, 1, cv::LINE_AA);
        }
    }
    // So that a point seen at (u, v) in the picture can be moved to its photo coordinates:
    // x = box.x + (u + 0.5) / scale - 0.5.
    std::cout << argv[3] << ": box " << box.x << " " << box.y << " scale " << scale << "\n";
    if (!compare_path.empty()) {
        const std::vector<cv::Point2f> other = readPts(compare_path);
        if (other.size() != 68) {
            std::cerr << compare_path << ": expected 68 points, read " << other.size() << "\n";
            return 1;
        }
        for (int i = 0; i < 68; ++i) {
            const cv::Point2f q((other[i].x - box.x + 0.5f) * float(scale) - 0.5f,
                                (other[i].y - box.y + 0.5f) * float(scale) - 0.5f);
            cv::line(view, at(i), q, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
            cv::drawMarker(view, q, cv::Scalar(255, 255, 255), cv::MARKER_CROSS, 8, 1, cv::LINE_AA);
        }
    }
    if (!cv::imwrite(argv[3], view)) {
        std::cerr << argv[3] << ": cannot write\n";
        return 1;
    }
    return 0;
}
