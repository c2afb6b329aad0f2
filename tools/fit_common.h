// What `aam fit` and `aam evaluate --fit` share: the fit model and options from the command
// line, start points from a file, the overlay picture and the JSON of a fit.
#pragma once

#include "dataset.h"
#include "fitter.h"
#include "point_regressor.h"

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <string>

namespace aam::cli {

struct Fitting {
    fit::FitModel fm;
    fit::FitOptions options;
};
// solver: "project-out" | "simultaneous"; channels: "luminance" | "all" (colour models).
Fitting makeFitting(const AamModel& model, const std::string& solver, const std::string& channels);

// `--refine DIR`: a point regressor trained on the person's marked photos (readDataset of those
// folders; docs/fitting.md), to move fitted points off the model's shapes towards where such
// marks sit. Says on stderr how many photos it learnt from and how long it took. Fails naming
// the file when a photo is not marked with the model's points.
fit::PointRegressor trainRefiner(const std::vector<AnnotatedImage>& marked, const AamModel& model);

// A photo's start points (.pts or .asf), checked: the model's point count, finite values, each
// within the photo or its own size around it (fit::withinStartReach).
Shape readStartPoints(const std::string& path, const AamModel& model, const cv::Mat& photo);

// The photo with the fitted mesh drawn over it, beside the model's rebuild of the fit (RGB).
// `params`: the fit's parameters when already measured (paramsOf), else they are measured here.
cv::Mat fitOverlay(const AamModel& model, const cv::Mat& photo, const Shape& points, const FaceParams* params = nullptr);

nlohmann::json fitJson(const fit::FitResult& r, const fit::FittedParams& params, double milliseconds);

// Creates a folder (and its parents) or fails naming it.
void makeOutputFolder(const std::string& path);

}  // namespace aam::cli
