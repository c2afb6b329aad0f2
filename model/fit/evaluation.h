// Measuring fits against marks: the perturbed-box protocol, point errors in pixels and
// normalised by the eye distance, and the cumulative error distribution (plot and CSV).
#pragma once

#include "landmarks.h"

#include <opencv2/core.hpp>
#include <random>
#include <string>
#include <vector>

namespace aam::fit {

// The ground truth's box, its centre moved by up to `shift` of the box size in x and y, its size
// scaled by up to `scale`, rotated by up to `degrees`: uniform draws (the usual protocol).
struct Perturbation {
    double shift = 0.05, scale = 0.05, degrees = 5;
};
Perturbation parsePerturbation(const std::string& text);  // "SHIFT,SCALE,DEGREES"

// The bounding box of a shape's points.
cv::Rect2d boundingBox(const Shape& shape);

// A start for fitting: the model's mean shape (`mean`, any frame) placed in the ground truth's
// box, then moved, scaled and rotated by one draw of the perturbation.
Shape perturbedStart(const Shape& mean, const Shape& truth, const Perturbation& p, std::mt19937& rng);

// Mean distance between corresponding points (pixels).
double meanPointError(const Shape& a, const Shape& b);

// Which points are the eyes, to normalise errors by the distance of the eye centres.
struct EyeGroups {
    std::vector<int> first, second;
};
// "A-B,C-D" (0-based, inclusive), checked against the point count.
EyeGroups parseEyeGroups(const std::string& text, int point_count);
// The built-in schemes' eyes by point count (58: the Cootes set's 10-17 and 18-25; 68: iBUG's
// 36-41 and 42-47); throws for other counts (give them with --eyes).
EyeGroups defaultEyeGroups(int point_count);
double eyeDistance(const Shape& truth, const EyeGroups& eyes);

// The cumulative error distribution: for each error, the share of fits at or below it.
// The CSV has one row per fit, sorted; the plot (RGB) marks `threshold` with a line.
std::string cedCsv(std::vector<double> errors);
cv::Mat cedPlot(std::vector<double> errors, double threshold, const std::string& title, int width = 640,
                int height = 420);

}  // namespace aam::fit
