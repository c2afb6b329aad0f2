// What every program that fits sets up the same way (`aam fit`, `aam evaluate --fit`, aam-track):
// the fit model and options from the command line's words, the point regressor trained on the
// person's marked photos, and the overlay picture of a fit.
#pragma once

#include "dataset.h"
#include "fitter.h"
#include "point_regressor.h"
#include "projection.h"

#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace aam::fit {

struct Fitting {
    FitModel fm;
    FitOptions options;
};
// solver: "project-out" | "simultaneous"; channels: "luminance" | "all" (colour models).
Fitting makeFitting(const AamModel& model, const std::string& solver, const std::string& channels);

// `--refine DIR`: a point regressor trained on the person's marked photos (readDataset of those
// folders; docs/fitting.md), to move fitted points off the model's shapes towards where such
// marks sit. Says on stderr how many photos it learnt from and how long it took. Fails naming
// the file when a photo is not marked with the model's points.
PointRegressor trainRefiner(const std::vector<AnnotatedImage>& marked, const AamModel& model);

// The photo with the fitted mesh drawn over it, beside the model's rebuild of the fit (RGB).
// `params`: the fit's parameters when already measured (paramsOf), else they are measured here.
cv::Mat fitOverlay(const AamModel& model, const cv::Mat& photo, const Shape& points, const FaceParams* params = nullptr);

}  // namespace aam::fit
