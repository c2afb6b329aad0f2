// The lines of a parameter file (aam-play --params-file): c as numbers separated by spaces or
// commas, or the name of one of the model's expressions; empty lines and # comments skipped.
// Parsed in place, allocation-free, with a message naming what is wrong.
#pragma once

#include "aamrt/model.h"

#include <cstddef>
#include <cstdio>
#include <string>

namespace aam::player {

enum class LineKind { Skip, Params, Error };

// c[0..count) from `line` (modified); `non_finite` when a value is NaN or infinite (an Error).
// A line may end with `head YAW [PITCH [ROLL]]` (degrees, target_text.h) for a model with a 3D
// shape: `head_degrees` (3 values) gets it, 0 0 0 without one.
LineKind parseLine(char* line, const aamrt::Model& model, float* c, int& count, bool& non_finite, char* message,
                   std::size_t message_size, float* head_degrees = nullptr);

// "(the model's expressions: smile, blink)" or "(this model has no named expressions)".
std::string expressionHintFor(const aamrt::Model& model);

// What is wrong with a line fgets read, or null: too long for the buffer, or holding a NUL byte.
const char* lineProblem(const char* line, std::size_t buffer_size, std::FILE* stream);

}  // namespace aam::player
