// The text form of a target, shared by stdin lines and keyframe scripts: either a c vector
// (numbers separated by spaces or commas, `1.5sd` in the mode's standard deviations; fewer than
// the model's parameters are padded with zeros)
// or `name [weight]` naming an expression (weight 1 when left out); either may end with
// `head YAW [PITCH [ROLL]]` (degrees; missing ones 0) for a model with a 3D shape, which turns
// the head (ParameterSpace::headValues); without it the head looks straight at the camera.
// `head ...` alone is the mean face so turned.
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

// Where the `head` clause of [begin, end) starts (a whole token), or null.
const char* findHeadClause(const char* begin, const char* end);
// Parses a `head YAW [PITCH [ROLL]]` clause, [begin, end) starting at `head`, into head[3]
// (degrees, missing ones 0). Fault::BadHeadPose or NonFinite on a bad clause.
TextParse parseHeadClause(const char* begin, const char* end, float* head);

// Reads one number of [begin, end) in the C locale ("1", "-0.5", "+2e-3"); false when the text is
// not exactly one number.
bool parseNumber(const char* begin, const char* end, float* value);

}  // namespace aam::player
