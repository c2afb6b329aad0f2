// Landmark templates for the annotator: which points a photo gets, their names, how they group
// and which lines join them (drawn on the page), and a mean shape to start from.
// Built in: "cootes58" (the bundled Cootes set's scheme) and "ibug68" (the 68-point iBUG
// scheme); others come from a small JSON template file (docs/annotate.md).
#pragma once

#include "landmarks.h"

#include <array>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <utility>
#include <vector>

namespace aam::annotate {

struct PointGroup {
    std::string name;
    std::vector<int> points;  // indices into the template's points, in drawing order
    bool closed = false;      // the group's outline is a closed loop (eyes, lips)
};

struct LandmarkTemplate {
    std::string name;
    std::vector<std::string> point_names;       // one per point, in marking order
    std::vector<PointGroup> groups;             // may be empty
    std::vector<std::pair<int, int>> lines;     // extra lines to draw between two points
    std::vector<std::array<int, 3>> triangles;  // a mesh to draw (may be empty)
    // Where the points usually sit, scaled to the unit box [0,1]^2 (x1, y1, ..., xn, yn), used
    // to start marking from a box the user drags around the face. Empty when unknown.
    Shape mean_shape;

    int pointCount() const { return int(point_names.size()); }
};

// The built-in templates' names ("cootes58", "ibug68").
std::vector<std::string> builtinTemplateNames();

// A built-in template by name; throws aam::Error listing the known names.
LandmarkTemplate builtinTemplate(const std::string& name);

// A built-in name, or else the path of a template file.
LandmarkTemplate resolveTemplate(const std::string& name_or_file);

// Parses a template file's text; `origin` names it in errors. Checks every index and number.
LandmarkTemplate parseTemplate(const std::string& text, const std::string& origin);
LandmarkTemplate loadTemplateFile(const std::string& path);

// The template for marking with a trained model (model/aam_model.h, a file of `aam train`):
// `name_or_file` (empty: the built-in template with the model's point count, ibug68 for 68,
// else cootes58) with its mean shape replaced by the model's. Throws aam::Error naming the model
// file when it cannot be read or its point count differs from the template's.
LandmarkTemplate templateForModel(const std::string& model_path, const std::string& name_or_file);

// A shape scaled into the unit box by its bounding box (what `mean_shape` holds); throws when
// the shape has no extent or a non-finite value.
Shape toUnitBox(const Shape& shape, const std::string& origin);

// The template as the page receives it (the same layout a template file has).
nlohmann::json templateToJson(const LandmarkTemplate& t);

}  // namespace aam::annotate
