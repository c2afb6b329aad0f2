// A few items evenly spread over many (every (n / at_most)-th, the first included): how the
// 3D mirror check and aam build's expression-apart fit take at most a few hundred of a video's
// thousands of frames, which say no more about what they measure.
#pragma once

#include <cstddef>
#include <vector>

namespace aam {

// Indices into `count` items: all of them when count <= at_most, else at_most evenly spread.
inline std::vector<std::size_t> evenlySpread(std::size_t count, std::size_t at_most)
{
    const std::size_t n = count < at_most ? count : at_most;
    std::vector<std::size_t> at;
    at.reserve(n);
    for (std::size_t k = 0; k < n; ++k)
        at.push_back(k * count / n);
    return at;
}

}  // namespace aam
