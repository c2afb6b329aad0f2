// The text form of a target, shared by stdin lines and keyframe scripts: either a c vector
// (numbers separated by spaces or commas, `1.5sd` in the mode's standard deviations; fewer than
// the model's parameters are padded with zeros)
// or `name [weight]` naming an expression (weight 1 when left out).
#pragma once

#include "input_faults.h"
#include "parameter_space.h"

#include <cstddef>

namespace aam::player {

enum class TextResult : uint8_t { Target, Empty, Fault };

struct TextParse {
    TextResult result = TextResult::Empty;
    Fault fault = Fault::BadNumber;  // when result == Fault
    char detail[64] = {};            // the offending token, for the message
};

// What a plain number of a c vector means: c itself, or standard deviations of its mode (a
// script's `units sd`). A number written with the suffix `sd` (`1.5sd`) is in sd either way.
enum class NumberUnit : uint8_t { C, Sd };

// Parses [begin, end) (no newline; '#' starts a comment) into c (space.dimension() values).
// No allocation. Values are not clamped here.
TextParse parseTargetText(const char* begin, const char* end, const ParameterSpace& space, float* c,
                          NumberUnit unit = NumberUnit::C);

// Reads one number of [begin, end) in the C locale ("1", "-0.5", "+2e-3"); false when the text is
// not exactly one number.
bool parseNumber(const char* begin, const char* end, float* value);

}  // namespace aam::player
