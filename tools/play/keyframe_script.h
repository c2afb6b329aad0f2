// A keyframe script: lines `TIME TARGET [linear|smooth]`, TIME in seconds (strictly increasing),
// TARGET a c vector or `name [weight]` (see target_text.h). Between two keyframes c moves
// linearly or along a smoothstep (3u^2 - 2u^3: no jump in speed at the keyframes); the keyword
// at the end of a line picks it for the segment that starts there, the directive
// `interpolation linear|smooth` sets it for the lines that follow. `units sd` makes the numbers
// of the following lines standard deviations of their modes (so one script moves any model
// alike; `units c`, the default, is c itself); `1.5sd` is in sd whatever the units. `loop`
// repeats the script with the last keyframe's time as period. '#' starts a comment. Before the
// first keyframe and after the last one, c holds still.
//
//   interpolation smooth
//   units sd
//   0.0 neutral
//   1.5 smile 0.8
//   3.0 surprise
//   4.0 0.5 -1.2 0.3 linear       (sd)
//
// Loading allocates; evaluate() does not.
#pragma once

#include "player_diagnostic.h"
#include "parameter_space.h"

#include <cstddef>
#include <vector>

namespace aam::player {

enum class Interpolation : uint8_t { Linear, Smooth };
bool parseInterpolation(const char* name, Interpolation* mode);

class KeyframeScript {
public:
    // Reads and parses a file; errors are "FILE:LINE: problem".
    int load(const char* path, const ParameterSpace& space, Interpolation defaultMode, Diagnostic& diag);
    // Parses text; `name` is used in messages.
    int parse(const char* text, size_t size, const char* name, const ParameterSpace& space,
              Interpolation defaultMode, Diagnostic& diag);

    // c (dimension() values) at time t seconds. No allocation.
    void evaluate(double t, float* c) const;

    int dimension() const { return dimension_; }
    size_t keyframeCount() const { return times_.size(); }
    double duration() const { return times_.empty() ? 0.0 : times_.back(); }
    bool loops() const { return loop_; }
    // Overrides the script's own `loop` line (aam-play --loop, or a script played once into a
    // file); false when looping is asked of a script whose last keyframe is at time 0.
    bool setLoop(bool loop);
    double keyframeTime(size_t i) const { return times_[i]; }

private:
    int dimension_ = 0;
    bool loop_ = false;
    std::vector<double> times_;
    std::vector<Interpolation> modes_;  // of the segment starting at each keyframe
    std::vector<float> values_;         // keyframeCount() x dimension_
};

}  // namespace aam::player
