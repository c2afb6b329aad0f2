// Pictures of a model (the paper's figures): the mean face, mode sheets (-3 sd, mean, +3 sd per
// mode, the paper's Tables 4-6) and a cumulative-variance plot. RGB or grey 8-bit images.
#pragma once

#include "aam_model.h"

#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace aam {

enum class ModeKind { Shape, Texture, Appearance };

cv::Mat meanFace(const AamModel& model, int size);

// One row per mode: -sd_multiple sd, mean, +sd_multiple sd, labelled.
cv::Mat modeSheet(const AamModel& model, ModeKind kind, int cell = 160, double sd_multiple = 3.0);

// Cumulative share of variance against the number of modes for shape, texture, appearance.
cv::Mat variancePlot(const AamModel& model, int width = 780, int height = 480);

// Writes mean.png, shape_modes.png, texture_modes.png, appearance_modes.png and variance.png
// into `folder` (created if missing); returns the paths written.
std::vector<std::string> writeSheets(const AamModel& model, const std::string& folder);

}  // namespace aam
