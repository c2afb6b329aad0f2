// The .pts reader the hand-built data tools here share (draw.cpp, mesh_check.cpp): the points
// between the braces, one "x y" a line. These tools stay outside the build (README.md), so they
// do not link model/landmarks.cpp, the product's checked reader.
#pragma once

#include <opencv2/core.hpp>

#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

inline std::vector<cv::Point2d> readPtsPoints(const std::string& path)
{
    std::ifstream in(path);
    std::string line;
    std::vector<cv::Point2d> points;
    bool inside = false;
    while (std::getline(in, line)) {
        if (line.find('{') != std::string::npos) {
            inside = true;
            continue;
        }
        if (line.find('}') != std::string::npos)
            break;
        double x, y;
        if (inside && std::sscanf(line.c_str(), "%lf %lf", &x, &y) == 2)
            points.emplace_back(x, y);
    }
    return points;
}
