#include "mark_tally.h"

#include "error.h"

#include <algorithm>
#include <cstdio>

namespace aam::bench {

void Tally::print() const
{
    double total = 0;
    std::size_t count = 0, over2 = 0;
    for (std::size_t f = 0; f < features_.size(); ++f) {
        std::vector<double> d = distances_[f];
        if (d.empty())
            continue;
        std::sort(d.begin(), d.end());
        double sum = 0;
        for (double v : d)
            sum += v;
        const auto beyond = std::size_t(std::count_if(d.begin(), d.end(), [](double v) { return v > 2; }));
        std::printf("%s: mean %.2f px, median %.2f px over %zu %s, %.0f%% more than 2 px apart\n",
                    features_[f].name, sum / double(d.size()), d[d.size() / 2], d.size(), noun_,
                    100.0 * double(beyond) / double(d.size()));
        total += sum;
        count += d.size();
        over2 += beyond;
    }
    if (count == 0)
        aam::fail("no mark could be carried: the photos are too unlike");
    std::printf("all: mean %.2f px over %zu %s, %.0f%% more than 2 px apart\n", total / double(count), count, noun_,
                100.0 * double(over2) / double(count));
}

}  // namespace aam::bench
