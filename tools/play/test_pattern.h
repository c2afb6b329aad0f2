// A picture made from c without a model, for bringing up a panel before a model is on the board
// (`--test-pattern`): eight colour bars in the frame's corners-to-edges order (so rotation and
// byte order are easy to check by eye), with a white marker in the top-left corner, and one
// horizontal bar per c value (up to 16) whose length shows c[i] / limit(i), centre at 0.
#pragma once

#include "player_frame.h"
#include "parameter_space.h"

namespace aam::player {

void renderTestPattern(const ParameterSpace& space, const float* c, const Frame& frame);

// Where a face of faceWidth x faceHeight goes on a display of width x height: scaled to fill
// the display less `margin` (a fraction of the smaller side) on every side, centred. For the
// runtime's pose (scale, translation).
struct Placement {
    double scale = 1.0;
    double offsetX = 0.0, offsetY = 0.0;  // top-left of the scaled face
};
Placement placeFace(double faceWidth, double faceHeight, int width, int height, double margin);

}  // namespace aam::player
