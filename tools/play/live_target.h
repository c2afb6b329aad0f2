// The latest target from live input and the smoothing toward it. The face approaches the
// target exponentially with a time constant, so it moves smoothly whatever the input rate is,
// and the same way at any frame rate.
#pragma once

#include "parameter_space.h"

#include <cstdint>

namespace aam::player {

class LiveTarget {
public:
    explicit LiveTarget(const ParameterSpace& space) : space_(&space) {}
    // Takes a new target (dimension() values); values beyond the limits are clamped.
    void set(const float* c);
    bool hasTarget() const { return updates_ > 0; }
    const float* values() const { return target_; }
    uint64_t updates() const { return updates_; }
    uint64_t clampedValues() const { return clamped_; }
    const ParameterSpace& space() const { return *space_; }

private:
    const ParameterSpace* space_;
    float target_[kMaxParams] = {};
    uint64_t updates_ = 0;
    uint64_t clamped_ = 0;
};

class Smoother {
public:
    // timeConstant seconds (0: jump to the target), frameInterval seconds per step.
    Smoother(int dimension, double timeConstant, double frameInterval);
    // Starts from c without smoothing (e.g. the first target).
    void reset(const float* c);
    // One frame: moves the state toward target and returns it. No allocation.
    const float* step(const float* target);
    const float* values() const { return state_; }
    double alpha() const { return alpha_; }

private:
    int dimension_;
    double alpha_;  // fraction of the remaining distance covered per frame
    float state_[kMaxParams] = {};
};

}  // namespace aam::player
