// What the player needs to know about the model's appearance parameters c: how many there are,
// how far each may go (the runtime clamps to +-3 sd), and the named expressions the trainer stored
// (`aam expression add`). The runtime's loaded model will implement this; ExpressionTable is a
// plain implementation for tests and for models without expressions.
#pragma once

#include <string>
#include <vector>

namespace aam::player {

// Upper bound on the number of c parameters, so per-frame vectors live on the stack.
constexpr int kMaxParams = 128;

class ParameterSpace {
public:
    virtual ~ParameterSpace() = default;
    virtual int dimension() const = 0;  // 1..kMaxParams
    // The largest allowed |c[i]|.
    virtual float limit(int i) const = 0;
    // The standard deviation of mode i over the training photos: a script's `1.5sd` is 1.5 times
    // it, so one script moves every model alike (a model's raw c range depends on its training).
    virtual float sd(int i) const = 0;
    // Copies the expression's c (dimension() values) into c; false when unknown. "neutral" need
    // not be stored: the player treats it as all zeros unless the model has its own.
    virtual bool expression(const char* name, float* c) const = 0;
    // How many of the dimension()'s values, at its end, are the head's pose rather than c: 3
    // (yaw, pitch, roll in degrees, rendered at a 3D pose) for a model with a 3D shape, else 0.
    virtual int headValues() const { return 0; }
    int modeCount() const { return dimension() - headValues(); }
    // What helps a person whose expression name is unknown (the names there are, how to get a new
    // one in), said after "unknown expression 'NAME'"; "" when there is nothing to add.
    virtual const char* unknownExpressionHint() const { return ""; }
};

class ExpressionTable final : public ParameterSpace {
public:
    // limits.size() is the dimension. Without sds, each mode's sd is a third of its limit (the
    // runtime clamps to +-3 sd). `head_values` (0 or 3) of them, at the end, are the head's.
    explicit ExpressionTable(std::vector<float> limits, std::vector<float> sds = {}, int head_values = 0);
    // c is padded with zeros or must not be longer than the dimension; false otherwise.
    bool add(const std::string& name, const std::vector<float>& c);

    int dimension() const override { return int(limits_.size()); }
    float limit(int i) const override { return limits_[size_t(i)]; }
    float sd(int i) const override { return sds_[size_t(i)]; }
    bool expression(const char* name, float* c) const override;
    int headValues() const override { return head_values_; }

private:
    std::vector<float> limits_, sds_;
    int head_values_ = 0;
    std::vector<std::string> names_;
    std::vector<std::vector<float>> values_;
};

// Clamps each value into +-limit(i); NaN becomes 0. Returns how many values were changed.
int clampToSpace(const ParameterSpace& space, float* c);

// Looks up `name` (with "neutral" as zeros when the space does not define it) and scales it by
// weight into c; the head's values (headValues()) are set to 0, straight at the camera. False
// when the name is unknown.
bool weightedExpression(const ParameterSpace& space, const char* name, float weight, float* c);

}  // namespace aam::player
