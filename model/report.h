// The training report: the paper's Tables 1-3 (per-mode standard deviation and cumulative
// variance for shape, texture and appearance), sample counts, convergence and timings.
#pragma once

#include "aam_model.h"
#include "trainer.h"

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>

namespace aam {

nlohmann::json reportJson(const AamModel& model, const TrainOptions& options, const TrainReport& report);

// A readable summary with the three mode tables.
std::string reportTable(const AamModel& model, const TrainReport& report);

// The avatar stream's model id of this model (aamrt::modelFingerprint of its appearance sds as
// float): the same as its exported .aamq's, so `aam inspect` shows which files belong together.
std::uint32_t streamFingerprint(const AamModel& model);
// A 32-bit value as eight hex digits, as the fingerprint is shown.
std::string hex8(std::uint32_t value);

// `aam inspect`: what a model file holds.
nlohmann::json modelSummaryJson(const AamModel& model);
std::string modelSummary(const AamModel& model);

// The 3D shape's lines of the summary (depth, modes, reprojection, the views it came from);
// the JSON object, null without a 3D shape.
std::string shape3dSummary(const Shape3dModel& shape);
nlohmann::json shape3dJson(const Shape3dModel& shape);

// Cumulative variance share after each mode of `all_variances` (1.0 at the end).
Vec cumulativeShare(const Vec& all_variances);

}  // namespace aam
