// The distances aam-marks-consistency measures, by feature (the cootes58 scheme's brows, eyes,
// nose, mouth and jaw, or all points), and how they are printed.
#pragma once

#include <cstddef>
#include <vector>

namespace aam::bench {

struct Feature {
    const char* name;
    int first, end;
};

// data/README.md: the cootes58 scheme's features.
inline const std::vector<Feature> kCootes58 = {{"brows", 0, 10}, {"eyes", 10, 26}, {"nose", 26, 37}, {"mouth", 37, 45},
                                        {"jaw", 45, 58}};

// Distances to the photos' own marks (of carried marks, or of second marks), by feature.
class Tally {
public:
    explicit Tally(std::vector<Feature> features) : features_(std::move(features)), distances_(features_.size()) {}
    // What is counted: "carried marks", or "points" marked twice.
    void counting(const char* noun) { noun_ = noun; }
    const std::vector<Feature>& features() const { return features_; }
    void add(std::size_t feature, double d) { distances_[feature].push_back(d); }
    void print() const;  // throws aam::Error when nothing was counted

private:
    std::vector<Feature> features_;
    std::vector<std::vector<double>> distances_;
    const char* noun_ = "carried marks";
};

}  // namespace aam::bench
