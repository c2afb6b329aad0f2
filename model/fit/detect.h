// Automatic initialisation for a person-specific model: its own mean face is searched for in the
// photo by normalised cross-correlation over a scale pyramid (cv::matchTemplate), a few of the
// best places are fitted at the coarse level, and the lowest residual is fitted to the end.
// A photo without the face still has a best place: its fit ends with a residual far beyond the
// training photos' and is reported lost, not as a face.
#pragma once

#include "fitter.h"

#include <opencv2/core.hpp>
#include <vector>

namespace aam::fit {

// A place where the mean face matched: its box in photo pixels and the correlation there.
struct FaceCandidate {
    cv::Rect2d box;
    double score = 0;
};

struct DetectOptions {
    int candidates = 10;           // best places fitted at the coarse level
    double min_face_share = 0.15;  // smallest face searched: this share of the photo's shorter side
    double max_face_share = 1.0;   // largest
    double scale_step = 1.19;      // between searched face sizes (2^(1/4))
};

// The best places of the mean face in the photo (the fit pyramid's full-size level), best first.
std::vector<FaceCandidate> findFaceCandidates(const FitModel& fm, const ImagePyramid& pyramid,
                                              const DetectOptions& options = {});

// Fits from each candidate at the coarse level, then the best to the end. `tried` (optional)
// receives the candidates with their coarse residuals. With no candidate at all (a photo too
// small to hold a face) the result has no points and its reason says so.
FitResult fitAutomatic(const FitModel& fm, const ImagePyramid& pyramid, const FitOptions& options = {},
                       const DetectOptions& detect = {}, std::vector<FaceCandidate>* tried = nullptr);

}  // namespace aam::fit
