// The 3D shape's tuning options that `aam train --3d` and `aam build --3d` share (docs/pose3d.md).
#pragma once

#include "model3d.h"  // RecoveryOptions, Shape3dModel

#include <CLI/CLI.hpp>

#include <map>
#include <string>

namespace aam::cli {

struct Shape3dTuning {
    int modes = 3;
    bool modes_given = false;  // --3d-modes on the command line (else a command may take fewer)
    double depth_prior = aam::pose3d::RecoveryOptions{}.depth_prior;
    double fit_weight = 0;  // stored as Shape3dModel::fit_weight; each command has its own default
};

// --3d-modes, --3d-depth-prior and --3d-fit-weight, each needing `with_3d` (the command's --3d
// flag). `fit_weight_why` ends the last one's help: why this command's default is what it is.
inline void addShape3dTuning(CLI::App& app, CLI::Option* with_3d, Shape3dTuning& tuning,
                             const std::string& fit_weight_why)
{
    app.add_option_function<int>(
           "--3d-modes", [&tuning](int k) { tuning.modes = k, tuning.modes_given = true; },
           "non-rigid modes of the 3D shape (default " + std::to_string(tuning.modes) + ")")
        ->check(CLI::Range(0, 12))
        ->needs(with_3d);
    app.add_option("--3d-depth-prior", tuning.depth_prior,
                   "strength of the prior on the face's depth against the views' evidence (docs/pose3d.md; off or 0: "
                   "the views alone)")
        ->capture_default_str()
        ->transform(CLI::Transformer(std::map<std::string, std::string>{{"off", "0"}}))
        ->check(CLI::Range(0.0, 100.0))
        ->needs(with_3d);
    app.add_option("--3d-fit-weight", tuning.fit_weight,
                   "the 2D+3D constraint's weight the model's fits take unless told otherwise (aam fit, aam-track "
                   "--shape3d-weight; off or 0: off; " +
                       fit_weight_why + ")")
        ->capture_default_str()
        ->transform(CLI::Transformer(std::map<std::string, std::string>{{"off", "0"}}))
        ->check(CLI::Range(0.0, aam::Shape3dModel::kMaxFitWeight))
        ->needs(with_3d);
}

}  // namespace aam::cli
