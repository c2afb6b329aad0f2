#include "points_json.h"

#include <algorithm>
#include <cmath>
#include <iterator>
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

std::string parseBodyVersion(const std::string& body)
{
    const nlohmann::json doc = nlohmann::json::parse(body, nullptr, false);
    if (doc.is_discarded() || !doc.is_object() || !doc.contains("version") || doc["version"].is_null())
        return "";
    if (!doc["version"].is_string())
        refuse("\"version\" must be a string");
    return doc["version"].get<std::string>();
}

namespace {

// The largest distance between two of the points (those that are placed, or only `among`).
double spreadOf(const EditPoints& points, const std::vector<int>& among)
{
    std::vector<PointXY> p;
    if (among.empty()) {
        for (const auto& q : points)
            if (q)
                p.push_back(*q);
    } else {
        for (int k : among)
            p.push_back(*points[std::size_t(k)]);
    }
    double spread = 0;
    for (std::size_t i = 0; i < p.size(); ++i)
        for (std::size_t j = 0; j < i; ++j)
            spread = std::max(spread, std::hypot(p[i].x - p[j].x, p[i].y - p[j].y));
    return spread;
}

}  // namespace

FitRequest parseFitRequest(const std::string& body, int point_count)
{
    using nlohmann::json;
    FitRequest r;
    if (body.empty())
        return r;
    json doc = json::parse(body, nullptr, false);
    if (doc.is_discarded())
        refuse("the fit request is not JSON");
    if (!doc.is_object())
        refuse("the fit request must be a JSON object");
    if (doc.contains("start")) {
        if (!doc["start"].is_string())
            refuse("\"start\" must be a string");
        r.start = doc["start"].get<std::string>();
    }
    static const char* const kStarts[] = {"open", "automatic", "box", "previous", "points"};
    if (std::none_of(std::begin(kStarts), std::end(kStarts), [&](const char* k) { return r.start == k; }))
        refuse("\"start\" must be open, automatic, box, previous or points");
    if (r.start == "box") {
        const json& b = doc.contains("box") ? doc["box"] : json();
        if (!b.is_array() || b.size() != 4 || !std::all_of(b.begin(), b.end(), [](const json& v) { return v.is_number(); }))
            refuse("\"box\" must be [x, y, width, height]");
        r.box = cv::Rect2d(b[0].get<double>(), b[1].get<double>(), b[2].get<double>(), b[3].get<double>());
        if (!std::isfinite(r.box.x) || !std::isfinite(r.box.y) || !(r.box.width >= 8 && r.box.height >= 8) ||
            !std::isfinite(r.box.width) || !std::isfinite(r.box.height))
            refuse("the box must be finite and at least 8 pixels wide and high");
    }
    if (r.start == "points") {
        r.points = parsePointsBody(json{{"points", doc.contains("points") ? doc["points"] : json()}}.dump(), true);
        if (int(r.points.size()) != point_count)
            refuse("expected " + std::to_string(point_count) + " points, got " + std::to_string(r.points.size()));
        if (doc.contains("fixed")) {
            const json& f = doc["fixed"];
            if (!f.is_array())
                refuse("\"fixed\" must be a list of point indices");
            for (const json& i : f) {
                if (!i.is_number_integer() || i.get<long long>() < 0 || i.get<long long>() >= point_count)
                    refuse("a fixed point index is not a point of the template");
                const int k = int(i.get<long long>());
                if (!r.points[std::size_t(k)])
                    refuse("fixed point " + std::to_string(k) + " is not placed");
                r.fixed.push_back(k);
            }
        }
        const int placed = int(std::count_if(r.points.begin(), r.points.end(), [](const auto& p) { return p.has_value(); }));
        if (placed < 3)
            refuse("a fit from points needs at least 3 placed points");
        if (placed < point_count && r.fixed.empty())
            refuse("points not placed need fixed points to place them by");
        // Points in one place say nothing of the face's size or turn: the model cannot be
        // placed through them (the solver used to fail with a 500).
        if (spreadOf(r.points, {}) < 1.0)
            refuse("the placed points all lie in one place: place points on different parts of the face");
        if (placed < point_count && spreadOf(r.points, r.fixed) < 1.0)
            refuse("the fixed points all lie in one place: the others cannot be placed by them; "
                   "fix points on different parts of the face");
    }
    return r;
}


}  // namespace aam::annotate
