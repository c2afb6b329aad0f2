// Texture sampling through the mesh and photometric normalisation.
#pragma once

#include "aam_model.h"

#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace aam {

// Reads the image at every sample point of the frame, warped onto `points` (the photo's own
// landmarks) through the mesh, by bilinear interpolation. Length samples * channels; colour
// interleaves R, G, B per sample. Grey levels 0..255.
Vec sampleTexture(const cv::Mat& image, const Shape& points, const ReferenceFrame& frame);

// Zero mean and unit variance (population variance over all elements).
Vec standardise(const Vec& g);

// g = (g' - beta) / alpha with beta the mean of g' and alpha = (g' . mean) / n, `mean` being a
// zero-mean unit-variance texture. Returns (alpha, beta).
struct Photometric {
    double alpha = 1, beta = 0;
};
Photometric normaliseTexture(const Vec& raw, const Vec& mean, Vec& normalised);

struct NormalisationResult {
    Mat textures;  // normalised, one column per image
    Vec mean;      // zero mean, unit variance
    std::vector<Photometric> photometric;
    int iterations = 0;
    double change = 0;  // RMS change of the mean in the last iteration
    bool converged = false;
};
// Iterates: normalise every texture against the mean, recompute and re-standardise the mean,
// until the mean changes by less than `tolerance` (RMS per element). A texture that cannot be
// normalised (flat, or uncorrelated with the mean) is an aam::Error naming names[column] when
// `names` has one for it.
NormalisationResult normaliseTextures(const Mat& raw, double tolerance = 1e-9, int max_iterations = 100,
                                      const std::vector<std::string>& names = {});

}  // namespace aam
