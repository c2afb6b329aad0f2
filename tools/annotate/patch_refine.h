// Point by point refinement of a fitted proposal against the photos already marked: the fit
// lands on the model's shapes, which a few photos span only roughly (docs/fitting.md: 2.8 px
// from the marks at best on held-out photos of the bundled man), while the marked photos show
// what the skin around each mark looks like. For each point, a patch around its mark in the
// most similar marked photos (brought to the photo's pose by the similarity between their marks
// and the fit) is searched for near the fitted point by normalised cross-correlation; where the
// references agree on a clear match the point moves there, elsewhere it keeps the fit.
#pragma once

#include "landmarks.h"

#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace aam::annotate {

struct MarkedReference {
    std::string path;  // the photo's file (a photo is never its own reference)
    cv::Mat grey;  // CV_8UC1
    Shape marks;   // its saved points, photo pixels
};

// Chosen on the goal test (tests/annotate/annotate_goal_test.cpp; docs/annotate.md): 5
// references agreeing within 3 px at correlation 0.7 gave 4.28 px against 4.45 px for the fit
// alone; 3 within 2 px at 0.8, 4.36; one reference, 4.54 (worse than none); patches of 15 or
// 31 pixels, 4.35.
struct PatchRefineOptions {
    int references = 5;        // the marked photos whose marks are closest in shape to the fit
    int half_patch = 10;       // patch of 21 x 21 pixels
    int search = 7;            // searched up to this far from the fitted point, pixels
    double min_score = 0.7;    // correlation a match needs
    double max_spread = 3.0;   // the references' matches must agree within this, pixels
};

// `photo` CV_8UC1; returns the refined points and, per point, whether it moved.
Shape refineByPatches(const cv::Mat& photo, const Shape& fitted, const std::vector<const MarkedReference*>& all,
                      const PatchRefineOptions& options = {}, std::vector<bool>* moved = nullptr);

}  // namespace aam::annotate
