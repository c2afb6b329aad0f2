// The JSON body of a points request: {"points": [[x, y], ..., null, ...]}, one entry per
// template point (null for one not placed yet). The parser is strict because the body comes
// from the network.
#pragma once

#include "image_folder.h"

#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace aam::annotate {

// Throws RequestError (400) naming the problem: not JSON, no "points" list, an entry that is
// neither null nor two numbers, a number that is not finite; null only when `allow_unplaced`.
EditPoints parsePointsBody(const std::string& body, bool allow_unplaced);

// The "version" a points body (or a DELETE's ?version=) was made from: the version of the
// photo's points the page last read (ImageFolder::version). Empty when not given (not checked).
// Throws RequestError (400) when it is there and not a string.
std::string parseBodyVersion(const std::string& body);

// The body of POST /api/fit/NAME (docs/annotate.md): {"start": "open"|"automatic"|"box"|
// "previous"|"points", "box": [x, y, w, h], "points": [[x, y] | null, ...], "fixed": [i, ...]};
// an empty body is {"start": "open"}. Throws RequestError (400) naming the problem: a box not
// finite or under 8 pixels, points not one per template point, a fixed index that is not a
// placed point, fewer than 3 points placed, unplaced points with no fixed ones to place them by.
struct FitRequest {
    std::string start = "open";
    cv::Rect2d box;
    EditPoints points;
    std::vector<int> fixed;
};
FitRequest parseFitRequest(const std::string& body, int point_count);

}  // namespace aam::annotate
