// The JSON body of a points request: {"points": [[x, y], ..., null, ...]}, one entry per
// template point (null for one not placed yet). The parser is strict because the body comes
// from the network.
#pragma once

#include "image_folder.h"

#include <string>

namespace aam::annotate {

// Throws RequestError (400) naming the problem: not JSON, no "points" list, an entry that is
// neither null nor two numbers, a number that is not finite; null only when `allow_unplaced`.
EditPoints parsePointsBody(const std::string& body, bool allow_unplaced);

}  // namespace aam::annotate
