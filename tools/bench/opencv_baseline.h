// The plain OpenCV way to synthesise a face from an Active Appearance Model, the bar aam-avatar
// measures its runtime against (README, "Where the bar is"): cv::PCA back-projection of the shape
// and the texture from c, the texture vector scattered into the reference image, then one
// cv::warpAffine per triangle (bilinear) into the output through a filled triangle mask, as in
// the usual OpenCV face-morphing code. Dense models only (the reference image is the samples).
// Desktop only: it links OpenCV.
#pragma once

#include "aam_model.h"
#include "float_renderer.h"

#include <opencv2/core.hpp>

#include <vector>

namespace aam::bench {

class OpenCvBaseline {
public:
    // Throws aam::Error for a subdivided model.
    explicit OpenCvBaseline(const AamModel& model);

    // c (appearance parameters) placed by `pose` into a width x height CV_8UC3 RGB (colour
    // models) or CV_8UC1 image on black.
    cv::Mat render(const Vec& c, const Pose& pose, int width, int height) const;

private:
    const AamModel& model_;
    cv::PCA shape_, texture_;              // means and the folded bases (rows: modes)
    std::vector<cv::Point> sample_pixel_;  // where each texture sample sits in the reference image
};

}  // namespace aam::bench
