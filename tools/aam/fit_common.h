// What `aam fit` and `aam evaluate --fit` share besides model/fit/fit_setup.h: start points from
// a file, the JSON of a fit, output folders.
#pragma once

#include "dataset.h"
#include "fit_setup.h"

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <string>

namespace aam::cli {

// A photo's start points (.pts or .asf), checked: the model's point count, finite values, each
// within the photo or its own size around it (fit::withinStartReach).
Shape readStartPoints(const std::string& path, const AamModel& model, const cv::Mat& photo);

nlohmann::json fitJson(const fit::FitResult& r, const fit::FittedParams& params, double milliseconds);

// Creates a folder (and its parents) or fails naming it.
void makeOutputFolder(const std::string& path);

}  // namespace aam::cli
