// Export of a float AamModel to the device format (.aamq) and the error the quantization causes.
#pragma once

#include "aam_model.h"

#include <cstdint>
#include <string>
#include <vector>

namespace aam {

struct ExportOptions {
    int shape_bits = 32;    // shape basis codes: 8, 16 or 32 bits (small; decides the covered pixels)
    int texture_bits = 8;   // texture basis codes: 8 or 16 bits
    int mean_bits = 8;      // texture mean: 8 bits (grey levels) or 16 bits (1/256 grey level)
    // The face's depths (HEAD_3D), so that the board can turn the head, when the model has a 3D
    // shape. Runtimes before HEAD_3D refuse a file with it ("15 sections"): false for them.
    bool head3d = true;
    // c's change with the head's angles (C_BY_ANGLES), with HEAD_3D, when the model learnt it
    // (docs/pose3d.md, "The expression apart from the pose"). Runtimes before it refuse a file
    // with it ("16 sections"): false for them.
    bool c_by_angles = true;
};

// What an export wrote beyond the bytes, for its report.
struct ExportSummary {
    double head3d_explained = 0;  // HEAD_3D: the share of the modes' 2D shape change its depths explain
};

// Folds the model into the .aamq layout: bases in c (one scale per mode, at +1 sd), the
// de-normalisation folded into the texture, the reference raster as copy/blend tables.
// Throws aam::Error when the model cannot be represented (non-positive sd, names too long, ...).
std::vector<std::uint8_t> exportAamq(const AamModel& model, const ExportOptions& options = {},
                                     ExportSummary* summary = nullptr);

// PSNR of the runtime's render of an .aamq against renderFloat() of the same c, over the face
// (pixels either renderer covers), at width x height with the default pose.
struct QuantizationCase {
    std::string name;  // "mean", "mode 3 +3 sd", "train 107_0764"
    double psnr_db = 0;
    double max_abs_error = 0;
};
struct QuantizationReport {
    std::vector<QuantizationCase> cases;
    double min_psnr_db = 0, mean_psnr_db = 0;
    std::string worst;
};
// `sweep_steps`: sd values tried per mode (the default is -3, -2, -1, 1, 2, 3).
QuantizationReport measureQuantization(const AamModel& model, const std::vector<std::uint8_t>& aamq, int width,
                                       int height, const std::vector<double>& sweep_sd = {-3, -2, -1, 1, 2, 3},
                                       bool training_params = true);

}  // namespace aam
