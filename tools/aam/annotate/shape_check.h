// Whether a complete shape looks like a face of the template: its Procrustes distance to the
// template's mean shape. A file with the right number of points in another scheme's order (an
// IMM .pts against cootes58) is a tangle far from the mean, though every point is inside the photo.
#pragma once

#include "landmarks.h"

namespace aam::annotate {

// Both shapes centred and scaled to unit RMS radius, `shape` rotated onto `mean`: the RMS
// distance of their points, in units of that radius (0 for the same shape in any pose).
double procrustesDistance(const Shape& shape, const Shape& mean);

// Beyond this a shape is judged implausible. Measured (tests/annotate/annotate_proposal_test.cpp
// checks both ends): the 22 bundled Cootes shapes lie 0.10-0.16 from the cootes58 mean (a mean
// of shapes each stretched into the unit box, so its proportions differ a little from any face),
// the two IMM .pts files, in IMM's own order, 0.99. The limit is 2.5 times the largest real one.
constexpr double kImplausibleDistance = 0.4;

}  // namespace aam::annotate
