// Appearance parameter vectors as text: numbers separated by commas and/or spaces.
#pragma once

#include "aam_model.h"

#include <string>
#include <vector>

namespace aam {

// Parses one line of numbers. Throws aam::Error naming `where` and the value's position on
// anything that is not a number, and on a value left out (`1,,2`, a comma at either end).
Vec parseParams(const std::string& text, const std::string& where);

// Every non-empty, non-comment ('#') line of a file as a vector.
std::vector<Vec> readParamsFile(const std::string& path);

std::string formatParams(const Vec& c);

}  // namespace aam
