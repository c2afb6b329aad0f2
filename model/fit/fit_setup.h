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
// solver: "project-out" | "simultaneous"; channels: "luminance" | "all" (colour models). The
// 2D+3D constraint's weight is the model's own (Shape3dModel::fit_weight; 0 without a 3D shape).
Fitting makeFitting(const AamModel& model, const std::string& solver, const std::string& channels);

// `--shape3d-weight K` (FitOptions::shape3d_weight): the 2D+3D constraint's weight, checked
// against the model: a weight above 0 for a model without a 3D shape is refused naming the file.
void setShape3dWeight(Fitting& fitting, const AamModel& model, const std::string& model_path, double weight);
inline constexpr const char* kShape3dWeightHelp =
    "the 2D+3D constraint's weight: 1/sd^2 of the 2D shape's departure from the projection of the model's "
    "3D shape (reference-frame pixels; aam train --3d); 0: off; default: the model's own (aam inspect shows it; "
    "aam build --3d sets 20, aam train --3d 0); at most 100 (beyond, the fit follows the 3D shape off the face)";

// `--refine DIR`: a point regressor trained on the person's marked photos (readDataset of those
// folders; docs/fitting.md), to move fitted points off the model's shapes towards where such
// marks sit. Says on stderr how many photos it learnt from and how long it took. Fails naming
// the file when a photo is not marked with the model's points.
PointRegressor trainRefiner(const std::vector<AnnotatedImage>& marked, const AamModel& model);

// The photo with the fitted mesh drawn over it, beside the model's rebuild of the fit (RGB).
// `params`: the fit's parameters when already measured (paramsOf), else they are measured here.
cv::Mat fitOverlay(const AamModel& model, const cv::Mat& photo, const Shape& points, const FaceParams* params = nullptr);

}  // namespace aam::fit
