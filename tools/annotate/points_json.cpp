#include "points_json.h"

#include <cmath>
#include <nlohmann/json.hpp>

namespace aam::annotate {

namespace {

[[noreturn]] void refuse(const std::string& message) { throw RequestError{400, message}; }

}  // namespace

EditPoints parsePointsBody(const std::string& body, bool allow_unplaced)
{
    using nlohmann::json;
    json doc = json::parse(body, nullptr, false);
    if (doc.is_discarded())
        refuse("the body is not valid JSON");
    if (!doc.is_object() || !doc.contains("points") || !doc["points"].is_array())
        refuse("the body must be {\"points\": [[x, y], ...]}");
    EditPoints points;
    const json& list = doc["points"];
    for (std::size_t i = 0; i < list.size(); ++i) {
        const json& p = list[i];
        if (p.is_null() && allow_unplaced) {
            points.emplace_back();
            continue;
        }
        if (!p.is_array() || p.size() != 2 || !p[0].is_number() || !p[1].is_number())
            refuse("point " + std::to_string(i) + " must be [x, y]" + (allow_unplaced ? " or null" : ""));
        const double x = p[0].get<double>(), y = p[1].get<double>();
        if (!std::isfinite(x) || !std::isfinite(y))
            refuse("point " + std::to_string(i) + " is not a finite number");
        points.push_back(PointXY{x, y});
    }
    return points;
}

}  // namespace aam::annotate
