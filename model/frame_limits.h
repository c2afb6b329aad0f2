// How large a reference frame may be. Rendering and exporting cost time and memory in
// proportion to the frame's pixels, so a frame must be no larger than what its model holds can
// use: the trainer refuses to make a larger one and the loader to read one (a small file that
// claims a 16384 x 16384 frame would otherwise take seconds and gigabytes to render).
#pragma once

#include "aam_model.h"

#include <cstdint>
#include <string>

namespace aam {

constexpr int kMaxFrameSide = 8192;                          // pixels, either side
constexpr std::int64_t kMaxFramePixels = 4096LL * 4096;      // width * height
constexpr int kDensePixelsPerSample = 8;                     // frame pixels per dense sample
constexpr int kPixelsPerSampleTriangle = 256;                // frame pixels per subdivided triangle
constexpr int kBoxPixelsPerFramePixel = 8;                   // sample triangles' boxes per frame pixel

// "" when the frame fits its mean shape, samples and (subdivided) sample triangles, else what
// is wrong: a side or the area above the limits; a frame larger than its mean shape's box and
// the border the trainer adds, or a mean shape or sample outside it; a dense frame with more
// than kDensePixelsPerSample pixels a sample; a subdivided one whose sample triangles are not
// the 4^K of its rounds, cover more than kPixelsPerSampleTriangle pixels each on average, or
// whose bounding boxes (what the rasteriser visits) add up to more than
// kBoxPixelsPerFramePixel times the frame.
std::string frameSizeProblem(const ReferenceFrame& frame);

}  // namespace aam
