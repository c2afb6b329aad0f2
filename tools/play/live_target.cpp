#include "live_target.h"

#include <cmath>
#include <cstring>

namespace aam::player {

void LiveTarget::set(const float* c)
{
    const int n = space_->dimension();
    std::memcpy(target_, c, size_t(n) * sizeof(float));
    clamped_ += uint64_t(clampToSpace(*space_, target_));
    ++updates_;
}

Smoother::Smoother(int dimension, double timeConstant, double frameInterval)
    : dimension_(dimension < 0 ? 0 : (dimension > kMaxParams ? kMaxParams : dimension)),
      alpha_(timeConstant > 0 ? 1.0 - std::exp(-frameInterval / timeConstant) : 1.0)
{
}

void Smoother::reset(const float* c)
{
    std::memcpy(state_, c, size_t(dimension_) * sizeof(float));
}

const float* Smoother::step(const float* target)
{
    for (int i = 0; i < dimension_; ++i)
        state_[i] = float(state_[i] + (target[i] - state_[i]) * alpha_);
    return state_;
}

}  // namespace aam::player
