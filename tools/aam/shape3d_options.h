// The 3D shape's tuning options that `aam train --3d` and `aam build --3d` share (docs/pose3d.md).
#pragma once

#include <CLI/CLI.hpp>

#include <map>
#include <string>

namespace aam::cli {

// --3d-modes and --3d-depth-prior, each needing `with_3d` (the command's --3d flag).
inline void addShape3dTuning(CLI::App& app, CLI::Option* with_3d, int& modes, double& depth_prior)
{
    app.add_option("--3d-modes", modes, "non-rigid modes of the 3D shape")
        ->check(CLI::Range(0, 12))
        ->capture_default_str()
        ->needs(with_3d);
    app.add_option("--3d-depth-prior", depth_prior,
                   "strength of the prior on the face's depth against the views' evidence (docs/pose3d.md; off or 0: "
                   "the views alone)")
        ->capture_default_str()
        ->transform(CLI::Transformer(std::map<std::string, std::string>{{"off", "0"}}))
        ->check(CLI::Range(0.0, 100.0))
        ->needs(with_3d);
}

}  // namespace aam::cli
