#include "parameter_space.h"

#include <cmath>
#include <cstring>

namespace aam::player {

ExpressionTable::ExpressionTable(std::vector<float> limits, std::vector<float> sds, int head_values)
    : limits_(std::move(limits)), sds_(std::move(sds)), head_values_(head_values)
{
    if (sds_.size() != limits_.size()) {
        sds_.clear();
        for (float limit : limits_)
            sds_.push_back(limit / 3.0f);
    }
}

bool ExpressionTable::add(const std::string& name, const std::vector<float>& c)
{
    if (c.size() > limits_.size() || name.empty())
        return false;
    std::vector<float> padded(limits_.size(), 0.0f);
    for (size_t i = 0; i < c.size(); ++i)
        padded[i] = c[i];
    names_.push_back(name);
    values_.push_back(std::move(padded));
    return true;
}

bool ExpressionTable::expression(const char* name, float* c) const
{
    for (size_t i = 0; i < names_.size(); ++i) {
        if (names_[i] == name) {
            std::memcpy(c, values_[i].data(), values_[i].size() * sizeof(float));
            return true;
        }
    }
    return false;
}

int clampToSpace(const ParameterSpace& space, float* c)
{
    int changed = 0;
    for (int i = 0; i < space.dimension(); ++i) {
        float limit = space.limit(i);
        float v = c[i];
        float clamped = std::isnan(v) ? 0.0f : (v > limit ? limit : (v < -limit ? -limit : v));
        if (clamped != v || std::isnan(v)) {
            c[i] = clamped;
            ++changed;
        }
    }
    return changed;
}

bool weightedExpression(const ParameterSpace& space, const char* name, float weight, float* c)
{
    const int n = space.modeCount();
    if (!space.expression(name, c)) {
        if (std::strcmp(name, "neutral") != 0)
            return false;
        for (int i = 0; i < n; ++i)
            c[i] = 0.0f;
    }
    for (int i = 0; i < n; ++i)
        c[i] *= weight;
    for (int i = n; i < space.dimension(); ++i)
        c[i] = 0.0f;
    return true;
}

}  // namespace aam::player
